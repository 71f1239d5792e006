//! `trinav eval`: planners x suite cells x instances, in parallel, resumable.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use trinav_eval::registry::{default_policies_dir, Registry, ALL_METHODS};
use trinav_eval::runner::{instances, run_eval, EvalSpec};
use trinav_eval::summary::{summarise, to_csv, to_markdown};
use trinav_sim::{DynamicsKind, Level};

/// Arguments of `trinav eval`.
#[derive(clap::Args)]
pub struct Args {
    /// Methods, comma-separated (built-in: ppo-nomap, ppo-nomap-sshape, ppo-standard,
    /// ppo-enhanced, ppo-avoid, mpc, dwa, apf, oracle, goal; or policy:DIR[+sshape]; a classical
    /// planner takes a TOML config as NAME:FILE.toml and S-shape as NAME+sshape).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "ppo-nomap,ppo-nomap-sshape,ppo-standard,ppo-enhanced,mpc,dwa,apf,oracle"
    )]
    pub methods: Vec<String>,
    /// World sizes (m), comma-separated: 5, 20.
    #[arg(long, value_delimiter = ',', default_value = "5,20")]
    pub sizes: Vec<u32>,
    /// Congestion levels, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "none,low,moderate,high")]
    pub levels: Vec<String>,
    /// Layout seeds per cell (default 96: with 4 targets, 384 episodes per cell, enough
    /// for a 95 % interval of +-5 points whatever the success rate).
    #[arg(long, default_value_t = 96)]
    pub layouts: u64,
    /// First layout seed.
    #[arg(long, default_value_t = 0)]
    pub first_layout: u64,
    /// Targets per layout (the suite places 8 per world; the first N are used).
    #[arg(long, default_value_t = 4)]
    pub targets: usize,
    /// Vehicle model: kinematic or quadrotor.
    #[arg(long, default_value = "kinematic")]
    pub dynamics: DynamicsKind,
    /// Sensor noise: on (the scenario's noise model) or off.
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    pub noise: String,
    /// Directory of the shipped policies (default: ./policies or $TRINAV_POLICIES).
    #[arg(long)]
    pub policies: Option<PathBuf>,
    /// Output directory (episodes.csv, summary.csv, summary.md). An existing
    /// episodes.csv is resumed: only missing episodes run.
    #[arg(long, default_value = "out/eval")]
    pub out: PathBuf,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the evaluation.
pub fn run(args: Args) -> Result<()> {
    let levels: Vec<Level> =
        args.levels.iter().map(|l| l.parse::<Level>().map_err(anyhow::Error::msg)).collect::<Result<_>>()?;
    for s in &args.sizes {
        anyhow::ensure!(*s == 5 || *s == 20, "--sizes: {s} is not a suite size (allowed: 5, 20)");
    }
    anyhow::ensure!(args.layouts >= 1, "--layouts must be at least 1");
    anyhow::ensure!(
        (1..=8).contains(&args.targets),
        "--targets must be in [1, 8] (the suite places 8 per world)"
    );
    let spec = EvalSpec {
        methods: args.methods.clone(),
        instances: instances(&args.sizes, &levels, args.first_layout, args.layouts, args.targets),
        dynamics: args.dynamics,
        sensor_noise: args.noise == "on",
    };
    let registry = Registry::new(args.policies.clone().unwrap_or_else(default_policies_dir));
    // One writer per output directory (episodes.csv is appended).
    let _lock = trinav_eval::io::lock_dir(&args.out)?;
    let summary = run_spec(&spec, &registry, &args.out, args.threads, args.quiet)?;
    println!("{summary}");
    println!("results: {}", args.out.display());
    Ok(())
}

/// Runs a spec into `out` and writes the summaries; returns the Markdown table. Shared
/// with `trinav reproduce`.
pub fn run_spec(
    spec: &EvalSpec,
    registry: &Registry,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
) -> Result<String> {
    let total = (spec.methods.len() * spec.instances.len()) as u64;
    let bar = ProgressBar::new(total);
    if quiet {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} episodes ({eta} left)")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let episodes = out.join("episodes.csv");
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build().context("thread pool")?;
    let rows = pool.install(|| run_eval(spec, registry, &episodes, &|| bar.inc(1)))?;
    bar.finish_and_clear();
    let order: Vec<String> =
        ALL_METHODS.iter().map(|s| s.to_string()).chain(spec.methods.iter().cloned()).collect();
    let cells = summarise(&rows, &order);
    trinav_eval::io::write_atomic(&out.join("summary.csv"), to_csv(&cells).as_bytes())?;
    let md = to_markdown(&cells, None);
    trinav_eval::io::write_atomic(&out.join("summary.md"), md.as_bytes())?;
    Ok(md)
}
