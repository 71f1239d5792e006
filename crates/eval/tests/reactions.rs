//! Reaction tests (the policies issue, item 3): hand-made situations in which every
//! shipped learned policy must do the obvious thing. Each policy is flown as its actor
//! alone (`policy:DIR`, no S-shape wrapper: the S-shape sweep is a deliberate command
//! when the actor holds still), kinematic model, noise off.
//!
//! The shipped policies fail most of these (docs/training.md, "Reaction tests", has the
//! measured commands), so the check is ignored until policies that pass ship:
//! `cargo test -p trinav-eval --test reactions -- --ignored`.

use std::path::{Path, PathBuf};
use trinav_eval::registry::Registry;
use trinav_eval::runner::PlannerFactory;
use trinav_sim::{run_episode, Scenario, Sim, SimOptions};

const POLICIES: [&str; 10] = [
    "paper-standard",
    "paper-enhanced",
    "paper-nomap",
    "paper-nomap-sshape",
    "trinav-avoid",
    "paper-standard-dagger",
    "paper-enhanced-dagger",
    "paper-nomap-mix",
    "paper-nomap-sshape-mix",
    "trinav",
];

fn policies() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies")
}

fn world(obstacles: &str, target: (f64, f64)) -> Scenario {
    let text = format!(
        "name = \"reaction\"\nworkspace = {{ x_min = -4.0, x_max = 4.0, y_min = -4.0, y_max = 4.0 }}\n\
         start = {{ x = 0.0, y = 0.0, yaw = 0.0 }}\ntargets = [{{ x = {}, y = {} }}]\nobstacles = [{obstacles}]\n",
        target.0, target.1
    );
    Scenario::from_toml_str(&text).unwrap()
}

/// The first `n` commands of `policy` (its actor) on `sc`, and the first step's readings.
fn commands(policy: &str, sc: &Scenario, n: usize) -> (Vec<f64>, Vec<Option<f64>>) {
    let registry = Registry::new(policies());
    let method = format!("policy:{}", policies().join(policy).display());
    let mut planner = registry.make(&method, sc).unwrap();
    let mut sim = Sim::new(sc, 0, &SimOptions { sensor_noise: false, ..SimOptions::default() }).unwrap();
    let ep = run_episode(&mut sim, planner.as_mut()).unwrap();
    let first = ep.records.first().map(|r| r.ranges.clone()).unwrap_or_default();
    (ep.records.iter().take(n).map(|r| r.r_cmd).collect(), first)
}

/// A wall across the heading, its surface 0.5 m ahead: turn (mean |r| >= 0.5 rad/s over the
/// first three steps).
fn wall_ahead(policy: &str) -> Result<(), String> {
    let sc =
        world("{ shape = \"wall\", x1 = 0.6, y1 = -3.0, x2 = 0.6, y2 = 3.0, thickness = 0.2 }", (3.0, 0.5));
    let (r, ranges) = commands(policy, &sc, 3);
    assert!(ranges[0].is_some_and(|d| (0.4..0.55).contains(&d)), "front reading {ranges:?}");
    let mean = r.iter().map(|x| x.abs()).sum::<f64>() / r.len() as f64;
    (mean >= 0.5).then_some(()).ok_or(format!("{policy}, wall 0.5 m ahead: commands {r:?}"))
}

/// A wall along the left side, the left beam reading about 0.1 m: turn right, away from it
/// (mean r <= -0.3 rad/s over the first two steps).
fn wall_at_left(policy: &str) -> Result<(), String> {
    let sc =
        world("{ shape = \"wall\", x1 = -2.0, y1 = 0.2, x2 = 3.0, y2 = 0.2, thickness = 0.2 }", (3.0, 0.0));
    let (r, ranges) = commands(policy, &sc, 2);
    assert!(ranges[1].is_some_and(|d| (0.05..0.15).contains(&d)), "left reading {ranges:?}");
    let mean = r.iter().sum::<f64>() / r.len() as f64;
    (mean <= -0.3).then_some(()).ok_or(format!("{policy}, left beam 0.1 m: commands {r:?}"))
}

/// Nothing in range and the target straight ahead: hold, |r| <= 0.1 rad/s for ten steps.
fn nothing_seen(policy: &str) -> Result<(), String> {
    let sc = world("", (3.0, 0.0));
    let (r, _) = commands(policy, &sc, 10);
    r.iter()
        .all(|x| x.abs() <= 0.1)
        .then_some(())
        .ok_or(format!("{policy}, nothing seen, target ahead: {r:?}"))
}

/// A cylinder on the line 1 m ahead (scenarios/single-obstacle.toml): pass it and reach
/// the target without touching it.
fn cylinder_on_the_line(policy: &str) -> Result<(), String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/single-obstacle.toml");
    let sc = Scenario::load(&path).unwrap();
    let registry = Registry::new(policies());
    let method = format!("policy:{}", policies().join(policy).display());
    let mut planner = registry.make(&method, &sc).unwrap();
    let mut sim = Sim::new(&sc, 0, &SimOptions { sensor_noise: false, ..SimOptions::default() }).unwrap();
    let ep = run_episode(&mut sim, planner.as_mut()).unwrap();
    ep.success()
        .then_some(())
        .ok_or(format!("{policy}, cylinder 1 m ahead: {:?} after {} steps", ep.termination, ep.steps))
}

/// `ppo-trinav` passes every check (the others are the ignored test below).
#[test]
fn ppo_trinav_reacts_to_what_its_beams_show() {
    let failed: Vec<String> = [wall_ahead, wall_at_left, nothing_seen, cylinder_on_the_line]
        .into_iter()
        .filter_map(|check| check("trinav").err())
        .collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
#[ignore = "the shipped policies fail it (docs/training.md, \"Reaction tests\")"]
fn every_shipped_policy_reacts_to_what_its_beams_show() {
    let mut failed = Vec::new();
    for p in POLICIES {
        for check in [wall_ahead, wall_at_left, nothing_seen, cylinder_on_the_line] {
            if let Err(e) = check(p) {
                failed.push(e);
            }
        }
    }
    assert!(
        failed.is_empty(),
        "{} of {} reaction checks failed:\n{}",
        failed.len(),
        4 * POLICIES.len(),
        failed.join("\n")
    );
}
