//! `trinav calibrate`: fits suite rules to the paper's path lengths and clearances
//! (trinav_eval::calibrate; docs/evaluation.md).

use super::progress::Reporter;
use anyhow::{Context, Result};
use std::path::PathBuf;
use trinav_eval::calibrate::{search, Space};
use trinav_eval::registry::Registry;
use trinav_eval::reproduce::Progress;

/// Arguments of `trinav calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// Parameter-space files (TOML: size, base suite, layouts, values to try per rule),
    /// comma-separated; each is searched into OUT/<file stem>/.
    #[arg(long, value_delimiter = ',', required = true, num_args = 1..)]
    pub space: Vec<PathBuf>,
    /// Output directory (per space: candidates.jsonl, resumed; report.md).
    #[arg(long, default_value = "out/calibrate")]
    pub out: PathBuf,
    /// Policies, threads, progress.
    #[command(flatten)]
    pub run: super::common::RunArgs,
}

/// Runs the search over every space, printing each report.
pub fn run(args: Args) -> Result<()> {
    // Every file is read and every candidate checked before anything is flown or written.
    let mut spaces = Vec::new();
    for p in &args.space {
        let space = Space::load(p).with_context(|| format!("--space {}", p.display()))?;
        space.candidates().with_context(|| format!("--space {}", p.display()))?;
        let stem = p.file_stem().and_then(|s| s.to_str()).context("--space: a file name is required")?;
        spaces.push((stem.to_string(), space));
    }
    let registry = Registry::new(args.run.policies_dir());
    let probe = trinav_sim::Suite::Dense.cell(trinav_sim::SuiteSize::S5, trinav_sim::Level::Low, 0);
    for (_, s) in &spaces {
        for m in &s.methods {
            trinav_eval::runner::PlannerFactory::make(&registry, m, &probe)
                .with_context(|| format!("methods: `{m}`"))?;
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.run.threads.unwrap_or(0))
        .build()
        .context("thread pool")?;
    let _lock = trinav_core::io::lock_dir(&args.out)?;
    for (stem, space) in &spaces {
        let progress = Reporter::new("candidates", args.run.quiet);
        progress.stage(stem);
        let dir = args.out.join(stem);
        let s = pool.install(|| search(space, &registry, &dir, &progress))?;
        progress.finish();
        println!("{}", trinav_eval::calibrate::report(space, &s));
        if let Some((best, _, _)) = s.ranked.first().filter(|b| b.2.is_finite()) {
            println!("best rules ({stem}):\n{}", toml::to_string(&best.rules)?);
        }
        println!("results: {} ({} candidates flown now)", dir.display(), s.flown);
    }
    Ok(())
}
