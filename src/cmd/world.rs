//! World selection shared by the subcommands that work on one world (`scenario`,
//! `simulate`): a scenario file, a generated suite cell, the paper's training world, or a
//! random layout of the paper's lab room.

use std::path::PathBuf;
use trinav_sim::{training_world, Level, Scenario, Suite, SuiteSize};

/// Which world to use. Flatten into a subcommand's `Args` with `#[command(flatten)]`.
#[derive(clap::Args, Debug, Clone)]
pub struct WorldArgs {
    /// Scenario TOML file (validated; errors name the field).
    #[arg(long, visible_alias = "from", conflicts_with_all = ["suite", "training", "lab"])]
    pub scenario: Option<PathBuf>,
    /// Use a generated suite cell: paper (fitted to the paper's tables), paper-v1 (its
    /// first fit), dense (obstacles over the whole ring), or a world family
    /// (docs/families.md).
    #[arg(long, conflicts_with_all = ["training", "lab"])]
    pub suite: Option<Suite>,
    /// Use the paper's training world (20 x 20 m, 16 static cylinders).
    #[arg(long, conflicts_with = "lab")]
    pub training: bool,
    /// Use a random layout of the paper's 1.63 x 2.0 m lab room (`trinav_sim::lab_world`:
    /// no obstacle, one, four, or a pendulum; layout seed --seed). `trinav-lab` trains on
    /// seeds of 2^32 and above, so lower seeds are held out.
    #[arg(long)]
    pub lab: bool,
    /// Suite size (m).
    #[arg(long, default_value = "20")]
    pub size: SuiteSize,
    /// Suite congestion level.
    #[arg(long, default_value = "high")]
    pub level: Level,
    /// Layout seed of a generated world (`simulate`: also the sensor-noise seed unless
    /// --noise-seed is given).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

impl WorldArgs {
    /// Loads or generates the world (a generated one with layout seed `seed`).
    pub fn load(&self) -> anyhow::Result<Scenario> {
        let seed = self.seed;
        if let Some(p) = &self.scenario {
            Ok(Scenario::load(p)?)
        } else if self.training {
            Ok(training_world(seed))
        } else if self.lab {
            Ok(trinav_sim::lab_world(seed))
        } else if let Some(suite) = self.suite {
            Ok(suite.cell(self.size, self.level, seed))
        } else {
            anyhow::bail!(
                "choose a world: --scenario FILE, --suite NAME (one of {}; with --size, --level, --seed), --training, or --lab (with --seed)",
                Suite::names()
            )
        }
    }
}
