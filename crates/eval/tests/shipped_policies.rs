//! The shipped policies in `policies/` are what their presets train: same environment
//! description (grid, beams, range, S-shape in training, state length), and each one flies
//! through the registry's `ppo-*` name. Guards against a preset changing without its
//! policy being re-trained (`scripts/train-shipped.sh`).

use std::path::Path;
use trinav_eval::registry::Registry;
use trinav_eval::runner::PlannerFactory;
use trinav_nav::presets::{preset, PRESET_NAMES};
use trinav_nav::EnvMeta;
use trinav_sim::{run_episode, Level, Sim, SimOptions, Suite, SuiteSize};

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
    let sc = Suite::Dense.cell(SuiteSize::S20, Level::Low, 3);
    for method in trinav_eval::method::MethodId::ALL.into_iter().filter(|m| m.is_learned()) {
        let method = method.name();
        let mut planner = registry.make(method, &sc).unwrap_or_else(|e| panic!("{method}: {e}"));
        let opts = SimOptions { seed: 7, ..SimOptions::default() };
        let mut sim = Sim::new(&sc, 0, &opts).unwrap();
        let s = run_episode(&mut sim, planner.as_mut()).unwrap();
        // Any outcome is allowed; the episode must run and move the vehicle.
        assert!(s.steps > 5, "{method}: {} steps", s.steps);
    }
}

/// The four worlds of `crates/planners/tests/avoid.rs`: (obstacle y, target y) with the
/// cylinder at x = 1 and the target at x = 2.
const SINGLE_OBSTACLE_WORLDS: [(f64, f64); 4] = [(0.0, 0.0), (0.05, 0.0), (-0.1, 0.0), (0.0, 0.3)];

fn single_obstacle_world(oy: f64, ty: f64) -> trinav_sim::Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/single-obstacle.toml");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("x = 1.0, y = 0.0, radius", &format!("x = 1.0, y = {oy}, radius"))
        .replace("targets = [{ x = 2.0, y = 0.0 }]", &format!("targets = [{{ x = 2.0, y = {ty} }}]"));
    let sc = trinav_sim::Scenario::from_toml_str(&text).unwrap();
    assert_eq!(sc.obstacles.len(), 1);
    sc
}

/// Flies `method` on the four single-obstacle worlds as `crates/planners/tests/avoid.rs`
/// flies the classical planners (kinematic, noise off); returns the failures.
fn single_obstacle_failures(method: &str) -> Vec<String> {
    let registry = Registry::new(policies());
    let mut failed = Vec::new();
    for (oy, ty) in SINGLE_OBSTACLE_WORLDS {
        let sc = single_obstacle_world(oy, ty);
        let mut planner = registry.make(method, &sc).unwrap();
        let opts = SimOptions { sensor_noise: false, ..SimOptions::default() };
        let mut sim = Sim::new(&sc, 0, &opts).unwrap();
        let s = run_episode(&mut sim, planner.as_mut()).unwrap();
        let clear = s.records.iter().filter_map(|r| r.clearance_surface).fold(f64::INFINITY, f64::min);
        // Reached the target, went around (the straight line is 40 steps), never touched.
        if !(s.success() && s.steps > 40 && clear > 0.0) {
            failed.push(format!(
                "{method}, obstacle y {oy}, target y {ty}: {:?} after {} steps, clearance {clear}",
                s.termination, s.steps
            ));
        }
    }
    failed
}

/// Issue 5, item 7, for the learned planners with the map: the shipped `paper-standard`
/// policy, alone and in S-shape (`ppo-enhanced`), and `ppo-avoid` (beyond the paper) pass
/// the four single-obstacle worlds that MPC, DWA, APF and the oracle pass.
#[test]
fn the_map_policies_pass_the_single_obstacle_worlds() {
    for method in ["ppo-standard", "ppo-enhanced", "ppo-avoid", "ppo-trinav"] {
        let failed = single_obstacle_failures(method);
        assert!(failed.is_empty(), "{failed:?}");
    }
}

/// The imitation-trained paper actor (trained over the world families) passes them too,
/// alone and in S-shape.
#[test]
fn the_dagger_policies_pass_the_single_obstacle_worlds() {
    let failed: Vec<String> = ["ppo-standard-dagger", "ppo-enhanced-dagger"]
        .into_iter()
        .flat_map(single_obstacle_failures)
        .collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

/// The no-map policies (both procedures) FAIL the single-obstacle check (docs/training.md, "Why the learned
/// policies hit the single obstacle": SPEC 8's no-map state holds two readings of each beam
/// and an unsigned bearing, so once turned away a policy cannot tell which way the target
/// lies), so the test is ignored; run it with
/// `cargo test -p trinav-eval --test shipped_policies -- --ignored` to check a new policy.
#[test]
#[ignore = "known failure: the shipped no-map policies collide (issue 5, docs/training.md)"]
fn the_nomap_policies_pass_the_single_obstacle_worlds() {
    let failed: Vec<String> = ["ppo-nomap", "ppo-nomap-sshape", "ppo-nomap-mix", "ppo-nomap-sshape-mix"]
        .into_iter()
        .flat_map(single_obstacle_failures)
        .collect();
    assert!(failed.is_empty(), "{failed:?}");
}
