//! `trinav train`: train a PPO policy from a preset (a navigation preset, or the
//! Pendulum check of the learner).

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::builder::PossibleValuesParser;
use trinav_ppo::envs::Pendulum;
use trinav_ppo::{Env, EnvFactory, PpoConfig, TrainOptions, Trainer};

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
    /// PPO config overrides in TOML (fields of `PpoConfig`, on top of the preset).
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

/// Everything a preset defines.
struct Preset {
    cfg: PpoConfig,
    make_env: Box<EnvFactory>,
    make_eval_env: Box<EnvFactory>,
    steps: u64,
    eval_freq: u64,
    eval_episodes: usize,
    env_meta: serde_json::Value,
}

/// The presets: PPO config, env factory, eval env factory.
fn preset(name: &str, env_config: Option<&Path>) -> anyhow::Result<Preset> {
    if let Some(nav) = trinav_nav::presets::preset(name) {
        let mut env = nav.env.clone();
        if let Some(path) = env_config {
            let text =
                std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
            env = toml::from_str(&text).with_context(|| format!("in {}", path.display()))?;
        }
        env.validate()?;
        let meta = trinav_nav::train::env_meta(&env, Some(nav.name))?;
        return Ok(Preset {
            cfg: nav.ppo.clone(),
            make_env: trinav_nav::train::factory(&env),
            make_eval_env: trinav_nav::train::factory(&env),
            steps: nav.long_steps,
            eval_freq: trinav_nav::train::EVAL_FREQ,
            eval_episodes: trinav_nav::train::EVAL_EPISODES,
            env_meta: meta.to_json(),
        });
    }
    anyhow::ensure!(env_config.is_none(), "--env-config applies to navigation presets only");
    match name {
        "pendulum" => {
            let mk = || Box::new(|_i: usize| Box::new(Pendulum::new()) as Box<dyn Env>) as Box<EnvFactory>;
            Ok(Preset {
                cfg: PpoConfig::pendulum(),
                make_env: mk(),
                make_eval_env: mk(),
                steps: 200_000,
                eval_freq: 10_000,
                eval_episodes: 10,
                env_meta: serde_json::json!({"env": "Pendulum-v1", "max_episode_steps": 200}),
            })
        }
        other => anyhow::bail!(
            "unknown preset `{other}` (known: {}, pendulum)",
            trinav_nav::presets::PRESET_NAMES.join(", ")
        ),
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.print_env {
        let nav = trinav_nav::presets::preset(&args.preset).ok_or_else(|| {
            anyhow::anyhow!(
                "--print-env needs a navigation preset ({}), not `{}`",
                trinav_nav::presets::PRESET_NAMES.join(", "),
                args.preset
            )
        })?;
        print!("{}", toml::to_string(&nav.env).context("writing the environment as TOML")?);
        return Ok(());
    }
    let p = preset(&args.preset, args.env_config.as_deref())?;
    // One writer per output directory (checkpoints and progress.csv would interleave).
    let _lock = trinav_core::io::lock_dir(&args.out)?;
    let (steps, eval_freq, eval_episodes) = (p.steps, p.eval_freq, p.eval_episodes);
    let (mut trainer, env_meta) = trainer_for(&args, p)?;
    let default_steps = if args.paper_budget { trinav_nav::presets::PAPER_STEPS } else { steps };
    let total = args.steps.unwrap_or(if trainer.total_timesteps() > 0 {
        trainer.total_timesteps()
    } else {
        default_steps
    });
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    std::fs::write(args.out.join("config.toml"), trainer.config().to_toml_string())?;
    let opts = TrainOptions {
        total_timesteps: total,
        out_dir: Some(args.out.clone()),
        eval_freq: args.eval_freq.unwrap_or(eval_freq),
        n_eval_episodes: args.eval_episodes.unwrap_or(eval_episodes),
        checkpoint_freq: args.checkpoint_freq,
        progress: !args.no_progress,
        env_meta,
    };
    let start = std::time::Instant::now();
    let before = trainer.num_timesteps();
    let summary = trainer.learn(&opts)?;
    let csv = args.out.join("progress.csv");
    trinav_eval::reproduce::figures::training_curves(&csv, &args.out.join("curves"), &args.preset)?;
    println!("{}", trained_line(&trainer, &summary, total, before, start.elapsed().as_secs_f64(), &args.out));
    Ok(())
}

/// The trainer of a new run, or of the resumed one (whose seed, config and environment
/// the arguments cannot change), and the environment metadata its checkpoints carry.
fn trainer_for(args: &Args, p: Preset) -> anyhow::Result<(Trainer, serde_json::Value)> {
    Ok(match &args.resume {
        Some(dir) => {
            if args.config.is_some() {
                anyhow::bail!("--config cannot change a resumed run (its config is in the checkpoint)");
            }
            let (t, meta) = Trainer::resume(dir, p.make_env, Some(p.make_eval_env))
                .with_context(|| format!("resuming from {}", dir.display()))?;
            if let Some(seed) = args.seed.filter(|s| *s != t.seed()) {
                anyhow::bail!(
                    "--seed {seed} cannot change a resumed run: {} was trained with seed {} (drop --seed)",
                    dir.display(),
                    t.seed()
                );
            }
            if meta != p.env_meta {
                anyhow::bail!(
                    "checkpoint env_meta {meta} does not match preset `{}` ({})",
                    args.preset,
                    p.env_meta
                );
            }
            (t, meta)
        }
        None => {
            let cfg = match &args.config {
                Some(path) => {
                    let s = std::fs::read_to_string(path)
                        .with_context(|| format!("reading {}", path.display()))?;
                    p.cfg.merge_toml_str(&s).with_context(|| format!("in {}", path.display()))?
                }
                None => p.cfg,
            };
            (Trainer::new(cfg, p.make_env, Some(p.make_eval_env), args.seed.unwrap_or(0))?, p.env_meta)
        }
    })
}

/// The line that reports a training: steps trained now and in all (saying when whole
/// updates rounded the budget up), time, and the evaluations.
fn trained_line(
    trainer: &Trainer,
    summary: &trinav_ppo::TrainSummary,
    total: u64,
    before: u64,
    seconds: f64,
    out: &Path,
) -> String {
    let last_eval = summary.updates.iter().rev().find_map(|u| u.eval_mean_reward);
    let per_update = trainer.config().rollout_size();
    let rounded = if summary.total_timesteps != total {
        format!(" ({total} asked; training runs whole updates of {per_update} steps)")
    } else {
        String::new()
    };
    let resumed = if before > 0 { format!(" after the {before} of the checkpoint") } else { String::new() };
    format!(
        "trained {} steps{resumed} in {:.1} s, {} in all{rounded}; best eval {}; last eval {}; outputs in {}",
        summary.total_timesteps - before,
        seconds,
        summary.total_timesteps,
        summary.best_eval.map(|v| format!("{v:.1}")).unwrap_or_else(|| "-".into()),
        last_eval.map(|v| format!("{v:.1}")).unwrap_or_else(|| "-".into()),
        out.display()
    )
}
