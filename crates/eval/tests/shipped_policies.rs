//! The shipped policies in `policies/` are what their presets train: same environment
//! description (grid, beams, range, S-shape in training, state length), and each one flies
//! through the registry's `ppo-*` name. Guards against a preset changing without its
//! policy being re-trained (`scripts/train-shipped.sh`).

use std::path::Path;
use trinav_eval::registry::Registry;
use trinav_eval::runner::PlannerFactory;
use trinav_nav::presets::{preset, PRESET_NAMES};
use trinav_nav::EnvMeta;
use trinav_sim::{paper_cell, run_episode, Level, Sim, SimOptions, SuiteSize};

fn policies() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies")
}

#[test]
fn shipped_policies_match_their_presets() {
    for name in PRESET_NAMES {
        let p = preset(name).unwrap();
        let policy =
            trinav_ppo::Policy::load(&policies().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let stored = EnvMeta::from_json(policy.env_meta()).unwrap();
        let want = trinav_nav::train::env_meta(&p.env, Some(name)).unwrap();
        assert_eq!(stored, want, "policies/{name} was not trained with the current `{name}` preset");
        assert_eq!(policy.obs_dim(), want.obs_len);
    }
}

#[test]
fn shipped_policies_fly_through_the_registry() {
    let registry = Registry::new(policies());
    let sc = paper_cell(SuiteSize::S20, Level::Low, 3);
    for method in ["ppo-standard", "ppo-enhanced", "ppo-nomap", "ppo-nomap-sshape", "ppo-avoid"] {
        let mut planner = registry.make(method, &sc).unwrap_or_else(|e| panic!("{method}: {e}"));
        let opts = SimOptions { seed: 7, ..SimOptions::default() };
        let mut sim = Sim::new(&sc, 0, &opts).unwrap();
        let s = run_episode(&mut sim, planner.as_mut()).unwrap();
        // Any outcome is allowed; the episode must run and move the vehicle.
        assert!(s.steps > 5, "{method}: {} steps", s.steps);
    }
}

/// Issue 5, item 7, for the learned planners: the single obstacle on the line to the
/// target (`crates/planners/tests/avoid.rs` passes it for MPC, DWA, APF and the oracle).
/// The four paper-preset policies FAIL it (docs/training.md, "The learned policies do not avoid a
/// single obstacle on the line"), so the test is ignored; run it with
/// `cargo test -p trinav-eval --test shipped_policies -- --ignored` to check a new policy.
#[test]
#[ignore = "known failure: the shipped policies collide (issue 5, docs/training.md)"]
fn shipped_policies_pass_a_single_obstacle_on_the_line() {
    // The world of crates/planners/tests/avoid.rs (a test there checks the file).
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/single-obstacle.toml");
    let sc = trinav_sim::Scenario::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let registry = Registry::new(policies());
    let mut failed = Vec::new();
    for method in ["ppo-standard", "ppo-enhanced", "ppo-nomap", "ppo-nomap-sshape"] {
        let mut planner = registry.make(method, &sc).unwrap();
        let opts = SimOptions { sensor_noise: false, ..SimOptions::default() };
        let mut sim = Sim::new(&sc, 0, &opts).unwrap();
        let s = run_episode(&mut sim, planner.as_mut()).unwrap();
        if !s.success() {
            failed.push(format!("{method}: {:?} after {} steps", s.termination, s.steps));
        }
    }
    assert!(failed.is_empty(), "{failed:?}");
}

/// Issue 5, item 7, for a learned planner with the map: the shipped `trinav-avoid` policy
/// (beyond the paper) passes the four single-obstacle worlds of
/// `crates/planners/tests/avoid.rs`, flown as that test flies the classical planners
/// (kinematic, noise off): it reaches the target, goes around (more than the 40 steps of
/// the straight line) and never touches the cylinder.
#[test]
fn the_avoid_policy_passes_the_single_obstacle_worlds() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/single-obstacle.toml");
    let base = std::fs::read_to_string(path).unwrap();
    let registry = Registry::new(policies());
    for (oy, ty) in [(0.0, 0.0), (0.05, 0.0), (-0.1, 0.0), (0.0, 0.3)] {
        let text = base
            .replace("x = 1.0, y = 0.0, radius", &format!("x = 1.0, y = {oy}, radius"))
            .replace("targets = [{ x = 2.0, y = 0.0 }]", &format!("targets = [{{ x = 2.0, y = {ty} }}]"));
        let sc = trinav_sim::Scenario::from_toml_str(&text).unwrap();
        assert_eq!(sc.obstacles.len(), 1);
        let mut planner = registry.make("ppo-avoid", &sc).unwrap();
        let opts = SimOptions { sensor_noise: false, ..SimOptions::default() };
        let mut sim = Sim::new(&sc, 0, &opts).unwrap();
        let s = run_episode(&mut sim, planner.as_mut()).unwrap();
        let clear = s.records.iter().filter_map(|r| r.clearance_surface).fold(f64::INFINITY, f64::min);
        assert!(s.success(), "obstacle y {oy}, target y {ty}: {:?} after {} steps", s.termination, s.steps);
        assert!(
            s.steps > 40 && clear > 0.0,
            "obstacle y {oy}, target y {ty}: {} steps, clearance {clear}",
            s.steps
        );
    }
    // The world really is in the way: the shipped paper-standard policy hits it.
    let sc = trinav_sim::Scenario::from_toml_str(&base).unwrap();
    let mut planner = registry.make("ppo-standard", &sc).unwrap();
    let mut sim = Sim::new(&sc, 0, &SimOptions { sensor_noise: false, ..SimOptions::default() }).unwrap();
    assert_eq!(
        run_episode(&mut sim, planner.as_mut()).unwrap().termination,
        trinav_sim::Termination::Collision
    );
}
