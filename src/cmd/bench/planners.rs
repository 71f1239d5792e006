//! `trinav bench planners`: planning time per step of every planner, measured the same
//! way (wall time of `Planner::plan` inside `run_episode`, one thread), on the paper's
//! high-congestion cells.

use anyhow::Result;
use std::path::PathBuf;
use trinav_eval::method::MethodId;
use trinav_eval::registry::{default_policies_dir, Registry};
use trinav_eval::runner::PlannerFactory;
use trinav_sim::{run_episode, Level, Sim, SimOptions, Suite, SuiteSize};

/// Arguments of `trinav bench planners`.
#[derive(clap::Args)]
pub struct Args {
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Methods, comma-separated (default: every built-in planner).
    #[arg(long, value_delimiter = ',')]
    pub methods: Option<Vec<String>>,
    /// Layouts per cell (each flown to target 0).
    #[arg(long, default_value_t = 4)]
    pub layouts: u64,
    /// Directory of the shipped policies.
    #[arg(long)]
    pub policies: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Row {
    method: String,
    size: u32,
    steps: usize,
    median_us: f64,
    mean_us: f64,
    p90_us: f64,
    p99_us: f64,
}

/// Runs the benchmark.
pub fn run(args: Args) -> Result<()> {
    let registry = Registry::new(args.policies.clone().unwrap_or_else(default_policies_dir));
    let methods: Vec<String> =
        args.methods.clone().unwrap_or_else(|| MethodId::ALL.iter().map(|m| m.to_string()).collect());
    let mut rows = Vec::new();
    for m in &methods {
        for size in [SuiteSize::S5, SuiteSize::S20] {
            let mut times = Vec::new();
            for layout in 0..args.layouts {
                let scenario = Suite::Dense.cell(size, Level::High, layout);
                let mut planner = registry.make(m, &scenario)?;
                let mut sim = Sim::new(&scenario, 0, &SimOptions { seed: layout, ..Default::default() })?;
                let ep = run_episode(&mut sim, planner.as_mut())?;
                times.extend(ep.records.iter().map(|r| r.plan_time_s * 1e6));
            }
            times.sort_by(|a, b| a.total_cmp(b));
            let q = |p: f64| times[((times.len() as f64 - 1.0) * p).round() as usize];
            rows.push(Row {
                method: m.clone(),
                size: if size == SuiteSize::S5 { 5 } else { 20 },
                steps: times.len(),
                median_us: q(0.5),
                mean_us: times.iter().sum::<f64>() / times.len() as f64,
                p90_us: q(0.9),
                p99_us: q(0.99),
            });
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "planning time per step (us), high congestion, one thread, {} layouts per cell",
            args.layouts
        );
        println!(
            "{:>18} {:>5} {:>7} {:>10} {:>10} {:>10} {:>10}",
            "method", "size", "steps", "median", "mean", "p90", "p99"
        );
        for r in &rows {
            println!(
                "{:>18} {:>5} {:>7} {:>10.1} {:>10.1} {:>10.1} {:>10.1}",
                r.method, r.size, r.steps, r.median_us, r.mean_us, r.p90_us, r.p99_us
            );
        }
        println!("paper (its implementation): PPO with map 77.77 ms, MPC 29-75 ms per step");
    }
    Ok(())
}
