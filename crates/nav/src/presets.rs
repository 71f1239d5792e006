//! Training presets: the paper's four variants.
//!
//! | preset | map | S-shape | inputs |
//! |---|---|---|---|
//! | `paper-standard` | yes | no | 68 |
//! | `paper-enhanced` | yes | yes | 68 |
//! | `paper-nomap` | no | no | 10 |
//! | `paper-nomap-sshape` | no | yes | 10 |
//!
//! Every preset uses the paper's PPO settings (SPEC section 9). Two budgets: the paper's
//! 55,296 steps, and our longer default (see [`Preset::long_steps`]) with which the shipped
//! policies were trained.
//!
//! Two deliberate departures from the paper's training setup, both measured (see
//! docs/training.md):
//! - worlds: the paper trains in one 20 x 20 m world with 16 static cylinders. A policy
//!   trained there for 400k steps reached 50 % on 20 x 20 high and 6 % on 5 x 5 high (both
//!   with moving obstacles it never saw). Training on the suite's low / moderate / high
//!   cells of both sizes (layout seeds disjoint from every test seed) is the default;
//!   `world = { kind = "paper-training" }` restores the paper's world;
//! - terminal reward R_bar = 50 (the paper does not state it; SPEC's default is 10): with
//!   10, a collision costs about as much as ten steps of shaping penalty while detouring,
//!   and at 300k steps the policy reached 33 % on 20 x 20 high against 65 % with 50;
//! - map presets: grid coverage 4 x 4 m (one of the paper's ablation values) instead of its
//!   default 2 x 2 m, with n = 128 and sigma = 16 cells kept (so 32 cells/m and a 0.5 m
//!   spread). A 2 m grid shows nothing beyond 1 m, which at 0.5 m/s and a 0.5 m turning
//!   radius is too late to turn: 1M steps, seed 1, 96 episodes per cell, coverage 2 m gave
//!   6 % (5 x 5 high) / 44 % (20 x 20 high), coverage 4 m gave 30 % / 68 %.

use crate::config::{NavEnvConfig, WorldDistribution};
use crate::reward::RewardConfig;
use trinav_grid::GridConfig;
use trinav_planners::SShapeConfig;
use trinav_ppo::PpoConfig;
use trinav_sim::{Level, SuiteSize};

/// The paper's training budget (steps): the checkpoint it selected.
pub const PAPER_STEPS: u64 = 55_296;

/// A named training recipe.
#[derive(Debug, Clone)]
pub struct Preset {
    /// Preset name.
    pub name: &'static str,
    /// Method name used in tables (the paper's).
    pub method: &'static str,
    /// Environment.
    pub env: NavEnvConfig,
    /// PPO hyperparameters.
    pub ppo: PpoConfig,
    /// S-shape applied at execution (wrapping the learned planner).
    pub execution_sshape: Option<SShapeConfig>,
    /// Our default (long) budget in environment steps.
    pub long_steps: u64,
    /// Default seed.
    pub seed: u64,
}

/// Names of all presets.
pub const PRESET_NAMES: [&str; 4] = ["paper-standard", "paper-enhanced", "paper-nomap", "paper-nomap-sshape"];

/// Grid coverage of the map presets (m): the paper's ablation value 4, not its default 2.
pub const MAP_COVERAGE_M: f64 = 4.0;

/// The long budget used for the shipped policies.
pub const LONG_STEPS: u64 = 1_000_000;

/// Looks up a preset by name.
pub fn preset(name: &str) -> Option<Preset> {
    let cells = [SuiteSize::S5, SuiteSize::S20]
        .into_iter()
        .flat_map(|s| [Level::Low, Level::Moderate, Level::High].into_iter().map(move |l| (s, l)))
        .collect();
    let base = NavEnvConfig {
        world: WorldDistribution::Suite { cells },
        reward: RewardConfig { r_bar: 50.0, ..RewardConfig::default() },
        ..NavEnvConfig::default()
    };
    let sshape = Some(SShapeConfig::default());
    // Map presets: 4 x 4 m coverage (see the module documentation).
    let grid = GridConfig { coverage_m: MAP_COVERAGE_M, ..GridConfig::default() };
    let (method, use_map, s) = match name {
        "paper-standard" => ("PPO-WithMap-NoSshape", true, None),
        "paper-enhanced" => ("PPO-WithMap-WithSshape", true, sshape),
        "paper-nomap" => ("PPO-NoMap-NoSshape", false, None),
        "paper-nomap-sshape" => ("PPO-NoMap-WithSshape", false, sshape),
        _ => return None,
    };
    let name = PRESET_NAMES.iter().find(|n| **n == name).copied()?;
    Some(Preset {
        name,
        method,
        env: NavEnvConfig { use_map, sshape: s, grid, ..base },
        ppo: PpoConfig::paper(),
        execution_sshape: s,
        long_steps: LONG_STEPS,
        seed: 1,
    })
}
