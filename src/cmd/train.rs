//! `trinav train`: train a PPO policy from a preset. The flags fill a
//! `trinav_nav::train::TrainRun`, which starts or resumes the run with every check; this
//! module reports it and draws the curves.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::builder::PossibleValuesParser;
use trinav_nav::train::{TrainEnv, TrainError, TrainRun};

/// Arguments of `trinav train`.
#[derive(clap::Args)]
pub struct Args {
    /// Training preset (environment + hyperparameters): a navigation preset
    /// (docs/training.md) or `pendulum` (the learner check).
    #[arg(long, default_value = "pendulum", value_parser = PossibleValuesParser::new(preset_names()))]
    pub preset: String,
    /// Total environment steps (default: the preset's; on resume: the original run's).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Seed of everything random (default 0; a resumed run keeps its own, and a
    /// different one given here is refused).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory (progress.csv, checkpoints/, curves.png/.svg, config.toml).
    #[arg(long, default_value = "runs/train")]
    pub out: PathBuf,
    /// Resume from a checkpoint directory (e.g. `runs/train/checkpoints/last`).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// PPO config overrides in TOML (fields of `PpoConfig`, on top of the preset; a
    /// resumed run keeps its checkpoint's, and overrides that change them are refused).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Navigation presets: a whole `NavEnvConfig` in TOML replacing the preset's
    /// environment (world distribution, grid, reward, S-shape, randomisation).
    #[arg(long)]
    pub env_config: Option<PathBuf>,
    /// Use the paper's training budget (55,296 steps) instead of the preset's long one.
    #[arg(long, conflicts_with = "steps")]
    pub paper_budget: bool,
    /// Evaluate every N env steps (default: the preset's; 0 = never).
    #[arg(long)]
    pub eval_freq: Option<u64>,
    /// Episodes per evaluation (default: the preset's).
    #[arg(long)]
    pub eval_episodes: Option<usize>,
    /// Periodic checkpoint every N env steps (0 = only last and best).
    #[arg(long, default_value_t = 0)]
    pub checkpoint_freq: u64,
    /// Hide the progress bar.
    #[arg(long)]
    pub no_progress: bool,
    /// Print the navigation preset's environment (`NavEnvConfig`) as TOML and exit: a
    /// complete starting point for `--env-config`.
    #[arg(long)]
    pub print_env: bool,
}

/// Every preset `--preset` takes.
fn preset_names() -> impl Iterator<Item = &'static str> {
    trinav_nav::presets::PRESET_NAMES.into_iter().chain(["pendulum"])
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.print_env {
        return print_env(&args.preset);
    }
    let run = train_run(&args)?;
    let training = run.start().map_err(|e| flag_error(e, &args.preset))?;
    let report = training.learn()?;
    let csv = args.out.join("progress.csv");
    trinav_eval::reproduce::figures::training_curves(&csv, &args.out.join("curves"), &args.preset)?;
    println!("{report}; outputs in {}", args.out.display());
    Ok(())
}

/// `--print-env`: the navigation preset's environment as TOML.
fn print_env(preset: &str) -> anyhow::Result<()> {
    let nav = trinav_nav::presets::preset(preset).ok_or_else(|| {
        anyhow::anyhow!(
            "--print-env needs a navigation preset ({}), not `{preset}`",
            trinav_nav::presets::PRESET_NAMES.join(", ")
        )
    })?;
    print!("{}", toml::to_string(&nav.env).context("writing the environment as TOML")?);
    Ok(())
}

/// The run the flags ask for: the preset's, with the flags' environment, PPO overrides,
/// seed, budget, resume and output settings.
fn train_run(args: &Args) -> anyhow::Result<TrainRun> {
    let mut run = TrainRun::named(&args.preset).ok_or_else(|| {
        anyhow::anyhow!(
            "unknown preset `{}` (known: {}, pendulum)",
            args.preset,
            trinav_nav::presets::PRESET_NAMES.join(", ")
        )
    })?;
    if let Some(path) = &args.env_config {
        let TrainEnv::Nav { env, .. } = &mut run.env else {
            anyhow::bail!("--env-config applies to navigation presets only");
        };
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        *env = toml::from_str(&text).with_context(|| format!("in {}", path.display()))?;
    }
    if let Some(path) = &args.config {
        run.ppo = merge_config(&run.ppo, path)?;
        run.ppo_given = true;
    }
    if args.paper_budget {
        run.default_steps = trinav_nav::presets::PAPER_STEPS;
    }
    run.seed = args.seed;
    run.steps = args.steps;
    run.resume = args.resume.clone();
    run.out_dir = Some(args.out.clone());
    run.eval_freq = args.eval_freq.unwrap_or(run.eval_freq);
    run.eval_episodes = args.eval_episodes.unwrap_or(run.eval_episodes);
    run.checkpoint_freq = args.checkpoint_freq;
    run.progress = !args.no_progress;
    Ok(run)
}

/// `--config`: PPO overrides in TOML on top of the preset's settings.
fn merge_config(base: &trinav_ppo::PpoConfig, path: &Path) -> anyhow::Result<trinav_ppo::PpoConfig> {
    let s = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    base.merge_toml_str(&s).with_context(|| format!("in {}", path.display()))
}

/// A refused resume in the flags' terms.
fn flag_error(e: TrainError, preset: &str) -> anyhow::Error {
    match e {
        TrainError::SeedChanged { dir, given, stored } => anyhow::anyhow!(
            "--seed {given} cannot change a resumed run: {} was trained with seed {stored} (drop --seed)",
            dir.display()
        ),
        TrainError::PpoChanged { .. } => {
            anyhow::anyhow!("--config cannot change a resumed run (its config is in the checkpoint)")
        }
        TrainError::EnvChanged { stored, wanted, .. } => {
            anyhow::anyhow!("checkpoint env_meta {stored} does not match preset `{preset}` ({wanted})")
        }
        e => e.into(),
    }
}
