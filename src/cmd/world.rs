//! World selection shared by the subcommands that work on one world (`scenario`,
//! `simulate`): a scenario file, a generated suite cell, or the paper's training world.

use std::path::PathBuf;
use trinav_sim::{training_world, Level, Scenario, Suite, SuiteSize};

/// Which world to use. Flatten into a subcommand's `Args` with `#[command(flatten)]`.
#[derive(clap::Args, Debug, Clone)]
pub struct WorldArgs {
    /// Scenario TOML file (validated; errors name the field).
    #[arg(long, visible_alias = "from", conflicts_with_all = ["suite", "training"])]
    pub scenario: Option<PathBuf>,
    /// Use a generated suite cell: paper (fitted to the paper's tables), dense, or a world
    /// family: forest, walls, arena, traffic, mixed (docs/families.md).
    #[arg(long, conflicts_with = "training")]
    pub suite: Option<Suite>,
    /// Use the paper's training world (20 x 20 m, 16 static cylinders).
    #[arg(long)]
    pub training: bool,
    /// Suite size: 5 or 20 (m).
    #[arg(long, default_value = "20")]
    pub size: SuiteSize,
    /// Suite congestion level: none, low, moderate, high.
    #[arg(long, default_value = "high")]
    pub level: Level,
}

impl WorldArgs {
    /// Loads or generates the world; `seed` is the layout seed of a generated one.
    pub fn load(&self, seed: u64) -> anyhow::Result<Scenario> {
        if let Some(p) = &self.scenario {
            Ok(Scenario::load(p)?)
        } else if self.training {
            Ok(training_world(seed))
        } else if let Some(suite) = self.suite {
            Ok(suite.cell(self.size, self.level, seed))
        } else {
            anyhow::bail!(
                "choose a world: --scenario FILE, --suite NAME (one of {}; with --size, --level, --seed), or --training",
                Suite::names()
            )
        }
    }
}
