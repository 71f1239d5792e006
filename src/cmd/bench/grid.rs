//! `trinav bench grid`: time one full grid step (update, decay, three beam marks, target
//! mark, extraction) for the paper's three resolutions in both modes, on one core.

use std::time::Instant;
use trinav_grid::{workload::BenchWorkload, GridConfig, GridMap, GridMode};

/// Arguments of `trinav bench grid`.
#[derive(clap::Args)]
pub struct Args {
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Timed steps per configuration.
    #[arg(long, default_value_t = 3000)]
    pub steps: usize,
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<()> {
    let steps = args.steps.max(10);
    let mut rows = Vec::new();
    for (n, sigma) in [(32usize, 4.0f64), (128, 16.0), (256, 32.0)] {
        for mode in [GridMode::Faithful, GridMode::Fast] {
            let cfg = GridConfig { mode, ..GridConfig::with_resolution(n, sigma) };
            let mut map = GridMap::new(cfg.clone())?;
            let mut flight = BenchWorkload::new(cfg.coverage_m);
            let (x, y, yaw) = flight.pose();
            map.reset(x, y, yaw);
            let mut times = vec![0.0f64; steps];
            let warm = steps / 10;
            for t in 0..warm + steps {
                let ((x, y, yaw), beams, target) = flight.next_inputs();
                let t0 = Instant::now();
                map.step(x, y, yaw, &beams, Some(target));
                let dt = t0.elapsed().as_secs_f64() * 1e6;
                std::hint::black_box(map.features());
                if t >= warm {
                    times[t - warm] = dt;
                }
            }
            times.sort_by(f64::total_cmp);
            let q = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
            rows.push(serde_json::json!({
                "n": n,
                "sigma_cells": sigma,
                "mode": format!("{mode:?}").to_lowercase(),
                "step_us_median": q(0.5),
                "step_us_p90": q(0.9),
                "steps": steps,
                "memory_bytes": map.memory_bytes(),
            }));
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&serde_json::json!({ "grid_step": rows }))?);
    } else {
        println!("grid step (update + decay + 3 beam marks + target mark + extraction), one core");
        println!(
            "{:>5} {:>6} {:>9} {:>12} {:>10} {:>10}",
            "n", "sigma", "mode", "median_us", "p90_us", "memory_kB"
        );
        for r in &rows {
            println!(
                "{:>5} {:>6} {:>9} {:>12.1} {:>10.1} {:>10.1}",
                r["n"],
                r["sigma_cells"],
                r["mode"].as_str().unwrap_or(""),
                r["step_us_median"].as_f64().unwrap_or(0.0),
                r["step_us_p90"].as_f64().unwrap_or(0.0),
                r["memory_bytes"].as_f64().unwrap_or(0.0) / 1000.0
            );
        }
        println!(
            "paper (its implementation, per planning step): 42.5 ms (n 32), 77.8 ms (n 128), 193 ms (n 256)"
        );
    }
    Ok(())
}
