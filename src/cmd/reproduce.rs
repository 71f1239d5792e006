//! `trinav reproduce`: every table of the paper beside the paper's numbers, with figures,
//! in one report (`<out>/report.md`). See `docs/reproduce.md`.

use super::progress::Reporter;
use std::path::PathBuf;
use trinav_eval::reproduce::{self as repro, Options, Plan};

/// Arguments of `trinav reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// Quick mode: shipped policies, 24 layouts x 4 targets per cell, missing ablation
    /// variants trained with the paper's 55,296 steps (about 2 minutes on 2 cores).
    #[arg(long)]
    pub quick: bool,
    /// Output directory (report.md, figures/, per-stage episodes CSVs, cache/). An
    /// interrupted run resumes from it.
    #[arg(long, default_value = "out/reproduce")]
    pub out: PathBuf,
    /// Policies, threads, progress.
    #[command(flatten)]
    pub run: super::common::RunArgs,
    /// Layout seeds per cell (default: 24 quick, 96 full).
    #[arg(long)]
    pub layouts: Option<u64>,
    /// Targets per layout, 1..=4 (default: 4 in both modes).
    #[arg(long)]
    pub targets: Option<usize>,
    /// Never train: evaluate only ablation variants with a shipped or cached checkpoint
    /// (both modes otherwise train the variants that have none, and cache them).
    #[arg(long)]
    pub no_train: bool,
    /// Training steps per ablation variant (default: 55,296 quick, the preset's long budget full).
    #[arg(long)]
    pub train_steps: Option<u64>,
    /// Suite of every stage: paper (fitted to the paper's path lengths and clearances),
    /// paper-v1 (its first fit), dense (obstacles over the whole ring), or a world family
    /// (docs/families.md).
    #[arg(long, default_value = "paper")]
    pub suite: trinav_sim::Suite,
    /// Skip the second environment table on the dense suite.
    #[arg(long)]
    pub no_dense: bool,
    /// Start every stage directory over instead of refusing results that were flown with
    /// other settings (another binary, suite, checkpoint).
    #[arg(long)]
    pub restart: bool,
    /// Skip the ablations.
    #[arg(long)]
    pub no_ablations: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut plan = if args.quick { Plan::quick() } else { Plan::full() };
    if let Some(l) = args.layouts {
        anyhow::ensure!(l >= 1, "--layouts must be at least 1");
        plan.layouts = l;
    }
    if let Some(t) = args.targets {
        anyhow::ensure!((1..=4).contains(&t), "--targets must be in [1, 4] (the suite places 4)");
        plan.targets = t;
    }
    if args.no_train {
        plan.train.train_missing = false;
    }
    if let Some(s) = args.train_steps {
        anyhow::ensure!(s >= 2048, "--train-steps must be at least 2048 (one PPO rollout)");
        plan.train.steps = s;
    }
    plan.suite = args.suite;
    plan.dense_env = !args.no_dense;
    plan.ablations = !args.no_ablations;
    plan.figures = !args.no_figures;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let _lock = trinav_core::io::lock_dir(&args.out)?;
    let opts = Options {
        out: args.out.clone(),
        policies: args.run.policies_dir(),
        threads: args.run.threads,
        plan,
        command,
        restart: args.restart,
    };
    let progress = Reporter::new("episodes", args.run.quiet);
    let o = repro::run(&opts, &progress)?;
    println!("reproduction finished in {:.0} s ({} episodes run now)", o.seconds, o.episodes_run);
    println!("report: {}", o.report.display());
    Ok(())
}
