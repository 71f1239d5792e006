//! `trinav simulate`: one episode of a scenario and target with a planner; prints the
//! outcome, optionally writes a JSON Lines trace and renders the trajectory.

use super::common::Noise;
use anyhow::Context;
use std::path::PathBuf;
use trinav_core::Planner;
use trinav_sim::{
    run_episode_with, write_trace, DynamicsKind, EpisodeOptions, Scenario, Sim, SimOptions, TraceHeader,
};

/// Arguments of `trinav simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// The world: --scenario FILE, --suite paper, or --training; --seed.
    #[command(flatten)]
    pub world: super::world::WorldArgs,
    /// Sensor-noise seed (default: --seed).
    #[arg(long, conflicts_with = "as_eval")]
    pub noise_seed: Option<u64>,
    /// Draw the sensor noise `trinav eval` draws for this instance (the suite cell, layout
    /// --seed and --target; or the scenario file's first repeat), so the episode is the
    /// one of its `episodes.csv` row, to trace it.
    #[arg(long)]
    pub as_eval: bool,
    /// Target index in the scenario.
    #[arg(long, default_value_t = 0)]
    pub target: usize,
    /// Planner: goal, mpc, dwa, apf, oracle, ppo-standard, ppo-enhanced, ppo-nomap,
    /// ppo-nomap-sshape, ppo-avoid, ppo-lab, or policy:DIR[+sshape]; a classical planner takes a TOML config
    /// as NAME:FILE.toml (e.g. dwa:my-dwa.toml) and S-shape as NAME+sshape; any of them
    /// stays inside the workspace as NAME+fence (docs/planners.md).
    #[arg(long, default_value = "goal")]
    pub planner: String,
    /// Sensor noise (range noise, dropouts, pose noise from the scenario).
    #[arg(long, default_value = "on")]
    pub noise: Noise,
    /// Dynamics model.
    #[arg(long, default_value = "kinematic")]
    pub dynamics: DynamicsKind,
    /// Write the trace (JSON Lines, docs/trace-format.md) here.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Render the world with the flown trajectory to this PNG (and an SVG beside it).
    #[arg(long)]
    pub render: Option<PathBuf>,
    /// Print the outcome as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Do not time the planner (`plan_time_s` = 0), so traces of the same seed are
    /// byte-identical.
    #[arg(long)]
    pub no_timing: bool,
}

/// Builds a planner by name. The one place where planner names are resolved.
pub fn make_planner(name: &str, scenario: &Scenario, _seed: u64) -> anyhow::Result<Box<dyn Planner>> {
    use trinav_eval::runner::PlannerFactory;
    let registry = trinav_eval::registry::Registry::new(trinav_eval::registry::default_policies_dir());
    registry.make(name, scenario)
}

/// The simulator seed `trinav eval` uses for the instance these arguments name.
fn eval_seed(args: &Args) -> anyhow::Result<u64> {
    use trinav_eval::runner::{Instance, World};
    let w = &args.world;
    let inst = if let Some(suite) = w.suite {
        Instance::suite(suite, w.size, w.level, w.seed, args.target)
    } else if let Some(p) = &w.scenario {
        Instance { world: World::File { scenario: p.display().to_string(), repeat: 0 }, target: args.target }
    } else {
        anyhow::bail!("--as-eval needs a world that `trinav eval` flies: --suite NAME or --scenario FILE");
    };
    Ok(inst.sim_seed())
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let sc = args.world.load()?;
    let seed = if args.as_eval { eval_seed(&args)? } else { args.noise_seed.unwrap_or(args.world.seed) };
    let opts = SimOptions { dynamics: args.dynamics, sensor_noise: args.noise.is_on(), seed };
    let mut sim = Sim::new(&sc, args.target, &opts)?;
    let mut planner = make_planner(&args.planner, &sc, seed)?;
    let header = TraceHeader::new(&sim, &planner.name());
    let eo = EpisodeOptions { record: true, time_planner: !args.no_timing };
    let s = run_episode_with(&mut sim, &mut planner, &eo)?;
    if let Some(p) = &args.trace {
        write_trace(p, &header, &s).with_context(|| format!("writing trace {}", p.display()))?;
    }
    if let Some(png) = &args.render {
        let mut world = trinav_viz::convert::world_of(&sc, 0.0);
        world.targets = vec![world.targets[sim.target_index()]];
        let traj = trinav_viz::trajectories::Trajectory::of_points(planner.name(), &s.positions());
        trinav_viz::trajectories::write_world(&world, &[traj], &sc.name, 800, png)?;
    }
    let clear: Vec<f64> = s.records.iter().filter_map(|r| r.clearance_centre).collect();
    let mean_clear = (!clear.is_empty()).then(|| clear.iter().sum::<f64>() / clear.len() as f64);
    if args.json {
        let v = serde_json::json!({
            "scenario": sc.name, "target": args.target, "planner": planner.name(),
            "dynamics": args.dynamics, "seed": seed, "termination": s.termination,
            "steps": s.steps, "time_s": s.final_state.t, "path_length_m": s.path_length(),
            "energy_j": s.energy_j, "mean_clearance_centre_m": mean_clear,
            "mean_plan_time_ms": s.mean_plan_time_s().map(|t| t * 1e3), "contact": s.contact,
        });
        println!("{v}");
    } else {
        let t = sim.target();
        println!(
            "{} target {} ({:.2}, {:.2}), planner {}, {} dynamics, noise {}, seed {}",
            sc.name,
            args.target,
            t.x,
            t.y,
            planner.name(),
            args.dynamics,
            args.noise,
            seed
        );
        println!(
            "{} after {} steps ({:.1} s): path {:.2} m, energy {:.1} J, mean clearance (to centre) {}",
            s.termination,
            s.steps,
            s.final_state.t,
            s.path_length(),
            s.energy_j,
            mean_clear.map_or("n/a".into(), |c| format!("{c:.2} m"))
        );
        if let Some(c) = &s.contact {
            println!(
                "hit obstacle {} ({}) at bearing {:.0} deg (body frame, + = left); {}",
                c.obstacle,
                c.kind.as_str(),
                c.bearing.to_degrees(),
                c.warning_steps.map_or("no beam ever returned from it".to_string(), |w| format!(
                    "a beam first returned from it {w} steps ({:.1} s) before",
                    w as f64 * sc.vehicle.dt
                ))
            );
        }
    }
    Ok(())
}
