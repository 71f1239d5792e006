//! `trinav bench sim`: simulator control steps per second on one core.

use trinav_core::{GoalPlanner, GoalPlannerConfig};
use trinav_sim::{
    bench::scaling_world, bench::steps_per_second, DynamicsKind, Level, Sim, SimOptions, Suite, SuiteSize,
};

/// Arguments of `trinav bench sim`.
#[derive(clap::Args)]
pub struct Args {
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Kinematic control steps per measurement.
    #[arg(long, default_value_t = 2_000_000)]
    pub steps: usize,
    /// Quadrotor control steps per measurement.
    #[arg(long, default_value_t = 20_000)]
    pub quad_steps: usize,
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<()> {
    let goal = || GoalPlanner::new(GoalPlannerConfig::default());
    let sc = Suite::Dense.cell(SuiteSize::S20, Level::High, 1);
    let mut sim = Sim::new(&sc, 0, &SimOptions::default())?;
    let kin = steps_per_second(&mut sim, &mut goal()?, args.steps);
    let quad = match Sim::new(&sc, 0, &SimOptions { dynamics: DynamicsKind::Quadrotor, ..Default::default() })
    {
        Ok(mut q) => Some(steps_per_second(&mut q, &mut goal()?, args.quad_steps)),
        Err(_) => None,
    };
    let mut scaling = Vec::new();
    for n in [10usize, 30, 100, 300, 1000] {
        let w = scaling_world(n, 1);
        let mut s = Sim::new(&w, 0, &SimOptions::default())?;
        let grid = steps_per_second(&mut s, &mut goal()?, args.steps / 4);
        s.set_broadphase(false);
        s.reset(0);
        let brute = steps_per_second(&mut s, &mut goal()?, args.steps / 4);
        scaling.push((n, grid, brute));
    }
    if args.json {
        let v = serde_json::json!({
            "kinematic_20x20_high_steps_per_s": kin,
            "quadrotor_20x20_high_steps_per_s": quad,
            "scaling": scaling.iter().map(|&(n, g, b)| serde_json::json!({
                "obstacles": n, "grid_steps_per_s": g, "brute_force_steps_per_s": b
            })).collect::<Vec<_>>(),
        });
        println!("{v}");
    } else {
        println!("kinematic, 3 beams, 20 x 20 high: {kin:.0} steps/s");
        match quad {
            Some(q) => println!("quadrotor, 3 beams, 20 x 20 high: {q:.0} steps/s"),
            None => println!("quadrotor: not available"),
        }
        println!("obstacles  grid steps/s  brute-force steps/s  (20 x 20 m, r = 0.1 m, half moving)");
        for (n, g, b) in scaling {
            println!("{n:>9}  {g:>12.0}  {b:>19.0}");
        }
    }
    Ok(())
}
