//! Episodes: terminations, energy, and bit-identical traces across runs and thread counts.

use trinav_core::{ConstantPlanner, GoalPlanner, GoalPlannerConfig, Vec2};
use trinav_sim::{
    read_trace, run_episode, run_episode_with, write_trace, EpisodeOptions, Level, ObstacleSpec, Scenario,
    Sim, SimOptions, StartPose, Suite, SuiteSize, Target, Termination, TraceHeader, Workspace,
};

fn goal() -> GoalPlanner {
    GoalPlanner::new(GoalPlannerConfig::default()).unwrap()
}

fn line(target: Vec2, obstacles: Vec<ObstacleSpec>) -> Scenario {
    let mut sc = Scenario::empty(
        "line",
        Workspace::centred_square(10.0),
        StartPose { x: 0.0, y: 0.0, yaw: 0.0 },
        Target { x: target.x, y: target.y, radius: 0.1 },
    );
    sc.obstacles = obstacles;
    sc
}

fn opts() -> SimOptions {
    SimOptions { sensor_noise: false, ..Default::default() }
}

#[test]
fn straight_to_the_target_is_success() {
    let sc = line(Vec2::new(2.01, 0.0), vec![]);
    let mut sim = Sim::new(&sc, 0, &opts()).unwrap();
    let s = run_episode(&mut sim, &mut goal()).unwrap();
    assert_eq!(s.termination, Termination::Success);
    // Within 0.1 m of x = 2.01 at 0.05 m per step: 39 steps to x = 1.95.
    assert_eq!(s.steps, 39);
    assert!((s.path_length() - 1.95).abs() < 1e-9, "{}", s.path_length());
    assert!((s.energy_j - 8.0 * 3.9).abs() < 1e-9, "{}", s.energy_j);
    assert_eq!(s.records.len(), 39);
    assert_eq!(s.records[0].ranges, vec![None; 3]);
    assert_eq!(s.records[0].clearance_centre, None);
    assert!(sim.step(0.0).is_err(), "stepping after the end is an error");
}

#[test]
fn obstacle_in_the_way_is_collision_and_seen() {
    let sc = line(Vec2::new(4.0, 0.0), vec![ObstacleSpec::cylinder(2.0, 0.0, 0.3)]);
    let mut sim = Sim::new(&sc, 0, &opts()).unwrap();
    assert!((sim.ranges()[0].unwrap() - 1.7).abs() < 1e-12);
    let s = run_episode(&mut sim, &mut goal()).unwrap();
    assert_eq!(s.termination, Termination::Collision);
    // Contact when x > 2 - 0.3 - 0.07 = 1.63: step 33 reaches 1.65.
    assert_eq!(s.steps, 33);
    let r = &s.records[10];
    assert!((r.clearance_centre.unwrap() - (2.0 - r.x)).abs() < 1e-12);
    assert!((r.clearance_surface.unwrap() - (1.7 - r.x)).abs() < 1e-12);
}

#[test]
fn leaving_the_workspace_is_exit_and_circling_is_timeout() {
    let mut sc = line(Vec2::new(0.0, 4.0), vec![]);
    sc.start.x = 0.02;
    let mut sim = Sim::new(&sc, 0, &opts()).unwrap();
    let s = run_episode(&mut sim, &mut ConstantPlanner(0.0)).unwrap();
    assert_eq!(s.termination, Termination::Exit);
    assert_eq!(s.steps, 100, "4.98 m to the edge at 0.05 m per step");
    sim.reset(0);
    // Commands beyond r_max are clipped: a 0.5 m radius circle never reaches the target.
    let s = run_episode(&mut sim, &mut ConstantPlanner(5.0)).unwrap();
    assert_eq!(s.termination, Termination::Timeout);
    assert_eq!(s.steps, 512);
    assert_eq!(s.records[3].r_cmd, 5.0);
    assert!(s.records[3].r <= 1.0);
}

#[test]
fn moving_obstacles_are_recorded_on_their_path() {
    let sc = line(
        Vec2::new(4.0, 4.0),
        vec![ObstacleSpec::linear(-2.0, -2.0, 0.2, Vec2::new(-2.0, 2.0), 0.25, 0.0)],
    );
    let mut sim = Sim::new(&sc, 0, &opts()).unwrap();
    let s = run_episode(&mut sim, &mut goal()).unwrap();
    for r in &s.records {
        let d = r.dynamic[0];
        let expected = sc.obstacles[0].position_at(r.t);
        assert_eq!((d.x, d.y, d.radius), (expected.x, expected.y, 0.2));
        assert!(d.x == -2.0 && (-2.0..=2.0).contains(&d.y));
    }
    let v = (s.records[11].dynamic[0].y - s.records[1].dynamic[0].y) / (s.records[11].t - s.records[1].t);
    assert!((v - 0.25).abs() < 1e-9);
}

fn trace_bytes(sc: &Scenario, target: usize, seed: u64, dir: &std::path::Path, tag: &str) -> Vec<u8> {
    let o = SimOptions { sensor_noise: true, seed, ..Default::default() };
    let mut sim = Sim::new(sc, target, &o).unwrap();
    let header = TraceHeader::new(&sim, "goal");
    let s = run_episode_with(&mut sim, &mut goal(), &EpisodeOptions { record: true, time_planner: false })
        .unwrap();
    let p = dir.join(format!("{tag}.jsonl"));
    write_trace(&p, &header, &s).unwrap();
    let t = read_trace(&p).unwrap();
    assert_eq!(t.steps, s.records);
    assert_eq!(t.header, header);
    std::fs::read(&p).unwrap()
}

#[test]
fn same_seed_same_trace_across_runs_and_thread_counts() {
    let dir = std::env::temp_dir().join(format!("trinav-sim-det-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut sc = Suite::Dense.cell(SuiteSize::S5, Level::High, 3);
    sc.sensors.dropout_prob = 0.05;
    sc.sensors.pose_noise_xy_std = 0.01;
    let jobs: Vec<(usize, u64)> = (0..8).map(|k| (k % 8, 100 + k as u64)).collect();
    let run = |threads: usize, tag: &str| -> Vec<Vec<u8>> {
        use rayon::prelude::*;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            jobs.par_iter().map(|&(t, s)| trace_bytes(&sc, t, s, &dir, &format!("{tag}-{t}-{s}"))).collect()
        })
    };
    let a = run(1, "a");
    let b = run(2, "b");
    let c = run(2, "c");
    assert_eq!(a, b);
    assert_eq!(b, c);
    // A different noise seed changes the trace.
    assert_ne!(trace_bytes(&sc, 0, 100, &dir, "x"), trace_bytes(&sc, 0, 101, &dir, "y"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn trace_has_the_documented_names() {
    let dir = std::env::temp_dir().join(format!("trinav-sim-names-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sc = Suite::Dense.cell(SuiteSize::S5, Level::Low, 1);
    let bytes = trace_bytes(&sc, 0, 1, &dir, "n");
    let text = String::from_utf8(bytes).unwrap();
    let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let h = &lines[0];
    assert_eq!(h["type"], "header");
    assert!(h["sensors"]["beams"][1]["angle"].as_f64().unwrap() > 1.5);
    assert!(
        h["sensors"]["beams"][0]["mount_x"].is_number() && h["sensors"]["beams"][0]["mount_y"].is_number()
    );
    assert_eq!(h["sensors"]["max_range"], 4.0);
    for k in ["x", "y", "radius"] {
        assert!(h["static_obstacles"][0][k].is_number(), "{k}");
        assert!(h["target"][k].is_number(), "{k}");
    }
    let s = &lines[1];
    assert_eq!(s["type"], "step");
    for k in ["t", "x", "y", "z", "yaw", "u", "r_cmd", "r", "energy_j"] {
        assert!(s[k].is_number(), "{k}");
    }
    assert!(s["ranges"].as_array().unwrap().len() == 3);
    for k in ["x", "y", "radius"] {
        assert!(s["dynamic"][0][k].is_number(), "{k}");
    }
    let last = lines.last().unwrap();
    assert_eq!(last["type"], "outcome");
    assert!(last["termination"].is_string());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn moving_obstacle_and_wall_collisions() {
    // A cylinder crossing the path at x = 1 from y = -2 upward at 0.25 m/s reaches the
    // line y = 0 at t = 8 s, when the vehicle (0.05 m per step) is long past x = 1: no hit.
    // Started at y = -0.5 it arrives at t = 2 s, just as the vehicle (x = 1 at t = 2 s) does.
    let crossing = |y0: f64| ObstacleSpec::linear(1.0, y0, 0.2, Vec2::new(1.0, 3.0), 0.25, 0.0);
    let sc = line(Vec2::new(4.0, 0.0), vec![crossing(-2.0)]);
    let s = run_episode(&mut Sim::new(&sc, 0, &opts()).unwrap(), &mut ConstantPlanner(0.0)).unwrap();
    assert_eq!(s.termination, Termination::Success);
    let sc = line(Vec2::new(4.0, 0.0), vec![crossing(-0.5)]);
    let s = run_episode(&mut Sim::new(&sc, 0, &opts()).unwrap(), &mut ConstantPlanner(0.0)).unwrap();
    assert_eq!(s.termination, Termination::Collision);
    assert!((15..=25).contains(&s.steps), "{}", s.steps);
    // A wall across the path: contact when x > 2 - 0.05 - 0.07.
    let sc =
        line(Vec2::new(4.0, 0.0), vec![ObstacleSpec::wall(Vec2::new(2.0, -1.0), Vec2::new(2.0, 1.0), 0.1)]);
    let s = run_episode(&mut Sim::new(&sc, 0, &opts()).unwrap(), &mut ConstantPlanner(0.0)).unwrap();
    assert_eq!(s.termination, Termination::Collision);
    assert!((s.final_state.x - 1.9).abs() < 1e-9, "{}", s.final_state.x);
}

#[test]
fn set_target_switches_the_goal() {
    let mut sc = line(Vec2::new(2.01, 0.0), vec![]);
    sc.targets.push(Target { x: -2.0, y: 0.0, radius: 0.1 });
    let mut sim = Sim::new(&sc, 0, &opts()).unwrap();
    sim.set_target(1).unwrap();
    sim.reset(0);
    assert_eq!(sim.target(), Vec2::new(-2.0, 0.0));
    assert!(sim.set_target(2).is_err());
    let s = run_episode(&mut sim, &mut goal()).unwrap();
    assert_eq!(s.termination, Termination::Success);
    assert!(s.final_state.x < -1.8);
}
