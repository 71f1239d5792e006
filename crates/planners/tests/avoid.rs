//! Closed loop in trinav-sim: every planner avoids a single obstacle placed on the straight
//! line to the target (issue 5, item 7), and the sparse planners never read the oracle.

use trinav_core::Planner;
use trinav_planners::{
    Apf, ApfConfig, Dwa, DwaConfig, Mpc, MpcConfig, Oracle, OracleConfig, SShape, SShapeConfig, TrackSearch,
};
use trinav_sim::{run_episode, DynamicsKind, Scenario, Sim, SimOptions, Termination};

/// 5 x 5 m centred on 0, start (0, 0) yaw 0, target (2, 0), one static cylinder r = 0.2
/// at (1, 0); default three beams, kinematic dynamics (yaw lag 0.1 s), no noise.
const SINGLE: &str = r#"
name = "single-obstacle-on-the-line"
workspace = { x_min = -2.5, x_max = 2.5, y_min = -2.5, y_max = 2.5 }
start = { x = 0.0, y = 0.0, yaw = 0.0 }
targets = [{ x = 2.0, y = 0.0 }]
obstacles = [{ shape = "cylinder", x = 1.0, y = 0.0, radius = 0.2 }]
"#;

fn planners() -> Vec<Box<dyn Planner>> {
    vec![
        Box::new(Mpc::new(MpcConfig::default()).unwrap()),
        Box::new(Dwa::new(DwaConfig::default()).unwrap()),
        Box::new(Apf::new(ApfConfig::default()).unwrap()),
        Box::new(Oracle::new(OracleConfig::default()).unwrap()),
        Box::new(TrackSearch::new(Default::default()).unwrap()),
        Box::new(SShape::new(SShapeConfig::default(), Mpc::new(MpcConfig::default()).unwrap()).unwrap()),
        Box::new(SShape::new(SShapeConfig::default(), Dwa::new(DwaConfig::default()).unwrap()).unwrap()),
    ]
}

fn run(scenario: &Scenario, p: &mut dyn Planner) -> (Termination, usize, f64) {
    let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: false, seed: 0 };
    let mut sim = Sim::new(scenario, 0, &opts).unwrap();
    let ep = run_episode(&mut sim, p).unwrap();
    let min_clear = ep.records.iter().filter_map(|r| r.clearance_surface).fold(f64::INFINITY, f64::min);
    (ep.termination, ep.steps, min_clear)
}

#[test]
fn every_planner_passes_a_single_obstacle_on_the_line() {
    let sc = Scenario::from_toml_str(SINGLE).unwrap();
    for mut p in planners() {
        let (term, steps, clear) = run(&sc, p.as_mut());
        assert_eq!(term, Termination::Success, "{} ended {term:?} after {steps} steps", p.name());
        // It had to go around: the straight line is 2 m = 40 steps at 0.5 m/s.
        assert!(steps > 40, "{}: {steps} steps", p.name());
        assert!(clear > 0.0, "{}: clearance {clear}", p.name());
    }
}

#[test]
fn the_obstacle_is_really_in_the_way() {
    // Control: the blind goal-seeking planner hits it.
    let sc = Scenario::from_toml_str(SINGLE).unwrap();
    let mut g = trinav_core::GoalPlanner::new(Default::default()).unwrap();
    let (term, _, _) = run(&sc, &mut g);
    assert_eq!(term, Termination::Collision);
}

#[test]
fn offset_obstacles_and_targets_are_passed_too() {
    for (oy, ty) in [(0.05, 0.0), (-0.1, 0.0), (0.0, 0.3)] {
        let s = SINGLE
            .replace("y = 0.0, radius", &format!("y = {oy}, radius"))
            .replace("targets = [{ x = 2.0, y = 0.0 }]", &format!("targets = [{{ x = 2.0, y = {ty} }}]"));
        let sc = Scenario::from_toml_str(&s).unwrap();
        for mut p in planners() {
            let (term, steps, _) = run(&sc, p.as_mut());
            assert_eq!(
                term,
                Termination::Success,
                "{} (obstacle y {oy}, target y {ty}): {term:?} after {steps}",
                p.name()
            );
        }
    }
}

/// Runs a planner on the sim but hands it the input with the oracle removed, and checks
/// that the commands are bit-identical to those it gives with the oracle present.
#[test]
fn sparse_planners_give_the_same_commands_without_the_oracle() {
    let sc = Scenario::from_toml_str(SINGLE).unwrap();
    let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: false, seed: 0 };
    let mut sparse: Vec<(Box<dyn Planner>, Box<dyn Planner>)> = vec![
        (
            Box::new(Mpc::new(MpcConfig::default()).unwrap()),
            Box::new(Mpc::new(MpcConfig::default()).unwrap()),
        ),
        (
            Box::new(Dwa::new(DwaConfig::default()).unwrap()),
            Box::new(Dwa::new(DwaConfig::default()).unwrap()),
        ),
        (
            Box::new(Apf::new(ApfConfig::default()).unwrap()),
            Box::new(Apf::new(ApfConfig::default()).unwrap()),
        ),
        (
            Box::new(TrackSearch::new(Default::default()).unwrap()),
            Box::new(TrackSearch::new(Default::default()).unwrap()),
        ),
    ];
    for (with, without) in sparse.iter_mut() {
        let mut sim = Sim::new(&sc, 0, &opts).unwrap();
        with.reset();
        without.reset();
        while sim.termination().is_none() {
            let input = sim.planner_input();
            assert!(input.oracle.is_some());
            let a = with.plan(&input);
            let b = without.plan(&trinav_core::PlannerInput { oracle: None, ..input });
            assert_eq!(a.to_bits(), b.to_bits(), "{} at step {}", with.name(), sim.step_index());
            sim.step(a).unwrap();
        }
    }
}

/// Pins the finding behind `MpcConfig::memory` defaulting to 1 s (docs/planners.md): with
/// the current readings only, the hit point slides along the cylinder with the front beam
/// as the vehicle turns, the MPC flips sides every step and drives into the obstacle.
#[test]
fn mpc_with_current_readings_only_chatters_into_the_obstacle() {
    let sc = Scenario::from_toml_str(SINGLE).unwrap();
    let cfg = MpcConfig {
        memory: trinav_planners::HitMemoryConfig { duration_s: 0.0, ..Default::default() },
        ..MpcConfig::default()
    };
    let mut p = Mpc::new(cfg).unwrap();
    let (term, _, _) = run(&sc, &mut p);
    assert_eq!(term, Termination::Collision);
}

#[test]
fn the_shipped_scenario_file_is_this_world() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/single-obstacle.toml");
    let file = Scenario::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(file, Scenario::from_toml_str(SINGLE).unwrap());
}

/// The gate worlds of `scenarios/avoid-gate/` (used by `scripts/train-shipped.sh` to pick
/// the `trinav-avoid` seed) are fair: each blocks the straight line (the blind goal seeker
/// hits the cylinder) and every classical planner, alone and in S-shape, passes it. Two
/// candidates were dropped for failing this: a cylinder at (1.3, 0) before a target at
/// (2, 0), which MPC hits, and one at (0.7, 0.05) before (1.5, 0), which APF hits.
#[test]
fn the_gate_worlds_block_the_line_and_every_classical_planner_passes_them() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/avoid-gate");
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert_eq!(files.len(), 8, "{files:?}");
    // The test's four worlds: (obstacle y, target y) with the cylinder at x = 1, target x = 2.
    let test_worlds = [(0.0, 0.0), (0.05, 0.0), (-0.1, 0.0), (0.0, 0.3)];
    for f in &files {
        let sc = Scenario::load(f).unwrap();
        assert_eq!(sc.obstacles.len(), 1, "{}", f.display());
        let o = sc.obstacles[0].position_at(0.0);
        let t = &sc.targets[0];
        assert!(
            !test_worlds.iter().any(|&(oy, ty)| (o.x, o.y, t.x, t.y) == (1.0, oy, 2.0, ty)),
            "{} is one of the test's worlds",
            f.display()
        );
        let mut g = trinav_core::GoalPlanner::new(Default::default()).unwrap();
        assert_eq!(run(&sc, &mut g).0, Termination::Collision, "{}: the line is not blocked", f.display());
        for mut p in planners() {
            let (term, steps, clear) = run(&sc, p.as_mut());
            assert_eq!(term, Termination::Success, "{} on {}: {term:?} after {steps}", p.name(), f.display());
            assert!(clear > 0.0);
        }
    }
}
