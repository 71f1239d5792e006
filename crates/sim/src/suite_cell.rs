//! The coordinates of a suite cell besides its suite: the world size ([`SuiteSize`]) and
//! the congestion level ([`Level`], SPEC section 6).

use serde::{Deserialize, Serialize};

/// Workspace size of a suite cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SuiteSize {
    /// 5 x 5 m.
    #[serde(rename = "5")]
    #[cfg_attr(feature = "clap", value(name = "5", alias = "5x5"))]
    S5,
    /// 20 x 20 m.
    #[serde(rename = "20")]
    #[cfg_attr(feature = "clap", value(name = "20", alias = "20x20"))]
    S20,
}

impl SuiteSize {
    /// Both sizes.
    pub const ALL: [SuiteSize; 2] = [SuiteSize::S5, SuiteSize::S20];

    /// Side length (m).
    pub fn side_m(&self) -> f64 {
        f64::from(self.metres())
    }

    /// Side length in whole metres (5 or 20), as CSVs and tables print it.
    pub fn metres(&self) -> u32 {
        match self {
            SuiteSize::S5 => 5,
            SuiteSize::S20 => 20,
        }
    }
}

impl std::fmt::Display for SuiteSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.metres())
    }
}

impl TryFrom<u32> for SuiteSize {
    type Error = String;
    /// A side in whole metres: 5 or 20.
    fn try_from(m: u32) -> Result<Self, String> {
        SuiteSize::ALL
            .into_iter()
            .find(|s| s.metres() == m)
            .ok_or_else(|| format!("{m} is not a suite size (allowed: 5, 20)"))
    }
}

impl std::str::FromStr for SuiteSize {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "5" | "5x5" => Ok(SuiteSize::S5),
            "20" | "20x20" => Ok(SuiteSize::S20),
            _ => Err(format!("unknown suite size `{s}`; expected 5 or 20")),
        }
    }
}

/// Congestion level of a suite cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// No obstacles.
    None,
    /// Low congestion.
    Low,
    /// Moderate congestion.
    Moderate,
    /// High congestion.
    High,
}

impl Level {
    /// Every level, in increasing congestion.
    pub const ALL: [Level; 4] = [Level::None, Level::Low, Level::Moderate, Level::High];

    /// (static, dynamic) obstacle counts for a size (SPEC section 6 table).
    pub fn counts(&self, size: SuiteSize) -> (usize, usize) {
        let k = match self {
            Level::None => 0,
            Level::Low => 1,
            Level::Moderate => 2,
            Level::High => 4,
        };
        let n = match size {
            SuiteSize::S5 => k,
            SuiteSize::S20 => 4 * k,
        };
        (n, n)
    }

    pub(crate) fn code(&self) -> u64 {
        *self as u64
    }

    /// Position in [`Level::ALL`] (0 for none to 3 for high): the index of per-level counts.
    pub fn index(&self) -> usize {
        *self as usize
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Level::None => "none",
            Level::Low => "low",
            Level::Moderate => "moderate",
            Level::High => "high",
        })
    }
}

impl std::str::FromStr for Level {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Level::None),
            "low" => Ok(Level::Low),
            "moderate" => Ok(Level::Moderate),
            "high" => Ok(Level::High),
            _ => Err(format!("unknown level `{s}`; expected none, low, moderate or high")),
        }
    }
}
