//! Arguments and values more than one subcommand takes.

use std::path::PathBuf;

/// How a subcommand that flies many episodes runs: where the shipped policies are, on how
/// many threads, and whether it reports progress. Flatten into its `Args`.
#[derive(clap::Args, Debug, Clone)]
pub struct RunArgs {
    /// Directory of the shipped policies (default: ./policies or $TRINAV_POLICIES).
    #[arg(long)]
    pub policies: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print no progress (neither the bar on a terminal nor the periodic lines otherwise).
    #[arg(long)]
    pub quiet: bool,
}

impl RunArgs {
    /// The policies directory given, else the default one.
    pub fn policies_dir(&self) -> PathBuf {
        self.policies.clone().unwrap_or_else(trinav_eval::registry::default_policies_dir)
    }
}

/// Sensor noise on or off.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Noise {
    /// The scenario's noise model: range noise, dropouts, pose noise.
    On,
    /// Exact ranges and poses.
    Off,
}

impl Noise {
    /// Whether the noise model is applied.
    pub fn is_on(self) -> bool {
        self == Noise::On
    }
}

impl std::fmt::Display for Noise {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.is_on() { "on" } else { "off" })
    }
}
