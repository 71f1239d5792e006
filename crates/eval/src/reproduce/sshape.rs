//! Stage 3: the S-shape amplitude and frequency tables (`tab:energy_comparison_A`,
//! `tab:energy_comparison_w`): the shipped enhanced policy wrapped at execution in each
//! (A, omega) the paper tried.

use super::factory::Alias;
use super::stage::Stages;
use crate::method::MethodId;
use crate::paper::{self, Setting};
use crate::summary::{summarise, CellSummary};
use anyhow::Result;
use std::f64::consts::TAU;
use trinav_planners::SShapeConfig;
use trinav_sim::{Level, SuiteSize};

/// One execution-time S-shape setting of the paper's tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SShapeSetting {
    /// A = 0: the policy without the S-shape wrapper.
    A0,
    /// A = 0.5, omega = 0.8 * 2 pi: the defaults, the row both tables share.
    A05W08,
    /// A = 1, omega = 0.8 * 2 pi.
    A1W08,
    /// A = 0.5, omega = 0.1 * 2 pi.
    A05W01,
    /// A = 0.5, omega = 1.6 * 2 pi.
    A05W16,
}

impl SShapeSetting {
    /// Every setting, in evaluation order.
    pub const ALL: [SShapeSetting; 5] = [Self::A0, Self::A05W08, Self::A1W08, Self::A05W01, Self::A05W16];

    /// The rows of `tab:energy_comparison_A`, in the paper's order.
    pub const AMPLITUDE: [SShapeSetting; 3] = [Self::A0, Self::A05W08, Self::A1W08];

    /// The rows of `tab:energy_comparison_w`, in the paper's order.
    pub const FREQUENCY: [SShapeSetting; 3] = [Self::A05W01, Self::A05W08, Self::A05W16];

    /// The method name of its rows in `sshape/episodes.csv`.
    pub const fn method(self) -> &'static str {
        match self {
            Self::A0 => "sshape:A0",
            Self::A05W08 => "sshape:A0.5-w0.8",
            Self::A1W08 => "sshape:A1-w0.8",
            Self::A05W01 => "sshape:A0.5-w0.1",
            Self::A05W16 => "sshape:A0.5-w1.6",
        }
    }

    /// The S-shape wrapper; `None` for A = 0.
    pub fn config(self) -> Option<SShapeConfig> {
        let d = SShapeConfig::default();
        match self {
            Self::A0 => None,
            Self::A05W08 => Some(d),
            Self::A1W08 => Some(SShapeConfig { amplitude: 1.0, ..d }),
            Self::A05W01 => Some(SShapeConfig { omega: 0.1 * TAU, ..d }),
            Self::A05W16 => Some(SShapeConfig { omega: 1.6 * TAU, ..d }),
        }
    }
}

/// What the S-shape stage produced.
#[derive(Debug, Clone, Default)]
pub struct SShapeReport {
    /// Whether the shipped enhanced policy was found (without it nothing is flown).
    pub policy_found: bool,
    /// Episodes per row.
    pub instances: usize,
    /// Per-setting summaries (method [`SShapeSetting::method`]).
    pub cells: Vec<CellSummary>,
}

impl SShapeReport {
    /// Our summary of a setting, if it was evaluated.
    pub fn cell(&self, s: SShapeSetting) -> Option<&CellSummary> {
        self.cells.iter().find(|c| c.method == s.method())
    }
}

/// The suite cell of both S-shape tables.
pub fn cell() -> (SuiteSize, Level) {
    match *paper::SSHAPE_SETTING {
        Setting::Sim { size, level, .. } => (size, level),
        _ => unreachable!("the S-shape tables are measured in a suite cell"),
    }
}

/// Flies every setting with the shipped enhanced policy.
pub fn run(st: &mut Stages<'_>) -> Result<SShapeReport> {
    let opts = st.opts;
    let (size, level) = cell();
    let insts = opts.plan.cell_instances(size, level);
    let mut r = SShapeReport { instances: insts.len(), ..Default::default() };
    let Some(ck) = st.checkpoint(MethodId::PpoEnhanced) else { return Ok(r) };
    r.policy_found = true;
    let methods: Vec<String> = SShapeSetting::ALL.iter().map(|s| s.method().to_string()).collect();
    for s in SShapeSetting::ALL {
        st.factory.alias(s.method(), Alias { checkpoint: ck.clone(), sshape: s.config() });
    }
    let rows = st.eval("s-shape", &opts.out.join("sshape"), &methods, &insts)?;
    r.cells = summarise(&rows, &methods);
    Ok(r)
}
