//! Success rate and plan time of the classical planners on the paper's scenario cells.
//!
//! `cargo run --release -p trinav-planners --example baselines -- [episodes] [dynamics]`
//! (default 50 layouts per cell, `kinematic`; `quadrotor` for the full model). Noise-free
//! sensing, seeds 0..episodes, target 0. The evaluation crate runs the full protocol; this
//! is the planners' own smoke check and doubles as a usage example.

use trinav_core::Planner;
use trinav_planners::{
    Apf, ApfConfig, Dwa, DwaConfig, Mpc, MpcConfig, Oracle, OracleConfig, SShape, SShapeConfig,
};
use trinav_sim::{run_episode, DynamicsKind, Level, Sim, SimOptions, Suite, SuiteSize, Termination};

fn make(name: &str) -> Box<dyn Planner> {
    match name {
        "mpc" => Box::new(Mpc::new(MpcConfig::default()).unwrap()),
        "mpc+sshape" => {
            Box::new(SShape::new(SShapeConfig::default(), Mpc::new(MpcConfig::default()).unwrap()).unwrap())
        }
        "dwa" => Box::new(Dwa::new(DwaConfig::default()).unwrap()),
        "apf" => Box::new(Apf::new(ApfConfig::default()).unwrap()),
        "oracle" => Box::new(Oracle::new(OracleConfig::default()).unwrap()),
        _ => Box::new(trinav_core::GoalPlanner::new(Default::default()).unwrap()),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let episodes: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(50);
    let dynamics = match args.get(2).map(String::as_str) {
        Some("quadrotor") => DynamicsKind::Quadrotor,
        _ => DynamicsKind::Kinematic,
    };
    let names = ["goal", "apf", "dwa", "mpc", "mpc+sshape", "oracle"];
    println!("| cell | planner | success % | collision | exit | timeout | mean plan time (us) | max (us) |");
    println!("|---|---|---|---|---|---|---|---|");
    for size in [SuiteSize::S5, SuiteSize::S20] {
        for level in [Level::None, Level::Low, Level::Moderate, Level::High] {
            for name in names {
                let mut p = make(name);
                let (mut ok, mut col, mut exit, mut tout) = (0, 0, 0, 0);
                let (mut t_sum, mut t_n, mut t_max) = (0.0, 0usize, 0.0f64);
                for seed in 0..episodes {
                    let sc = Suite::Dense.cell(size, level, seed);
                    let opts = SimOptions { dynamics, sensor_noise: false, seed };
                    let mut sim = Sim::new(&sc, 0, &opts).expect("paper cell builds");
                    let ep = run_episode(&mut sim, p.as_mut()).expect("episode runs");
                    match ep.termination {
                        Termination::Success => ok += 1,
                        Termination::Collision => col += 1,
                        Termination::Exit => exit += 1,
                        Termination::Timeout => tout += 1,
                    }
                    for r in &ep.records {
                        t_sum += r.plan_time_s;
                        t_n += 1;
                        t_max = t_max.max(r.plan_time_s);
                    }
                }
                println!(
                    "| {}x{} {:?} | {name} | {:.0} | {col} | {exit} | {tout} | {:.1} | {:.0} |",
                    size.side_m(),
                    size.side_m(),
                    level,
                    100.0 * ok as f64 / episodes as f64,
                    1e6 * t_sum / t_n.max(1) as f64,
                    1e6 * t_max
                );
            }
        }
    }
}
