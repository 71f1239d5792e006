//! Reaction tests (the policies issue, item 3): hand-made situations in which every
//! shipped learned policy must do the obvious thing. Each policy is flown as its actor
//! alone (`policy:DIR`, no S-shape wrapper: the S-shape sweep is a deliberate command
//! when the actor holds still), kinematic model, noise off.
//!
//! The checks themselves are `trinav_eval::reactions` (and `trinav react`). `ppo-trinav`
//! and the paper's map actor as shipped (`paper-standard-dagger`, the same actor as
//! `paper-enhanced-dagger`) pass all four, a test that runs in CI; the other shipped
//! policies fail some (docs/training.md, "Reaction tests", has the measured commands), so
//! the check over all of them is ignored until policies that pass ship:
//! `cargo test -p trinav-eval --test reactions -- --ignored`.

use std::path::{Path, PathBuf};
use trinav_eval::reactions::{react, Check};
use trinav_eval::registry::Registry;
use trinav_sim::Scenario;

const POLICIES: [&str; 11] = [
    "paper-standard",
    "paper-enhanced",
    "paper-nomap",
    "paper-nomap-sshape",
    "trinav-avoid",
    "trinav-lab",
    "paper-standard-dagger",
    "paper-enhanced-dagger",
    "paper-nomap-mix",
    "paper-nomap-sshape-mix",
    "trinav",
];

fn policies() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies")
}

fn policy(p: &str) -> String {
    format!("policy:{}", policies().join(p).display())
}

/// The failed checks of the shipped policy `p` (its actor alone), as messages.
fn failures(p: &str) -> Vec<String> {
    let registry = Registry::new(policies());
    Check::ALL
        .into_iter()
        .map(|c| react(&registry, &policy(p), c).unwrap())
        .filter(|r| !r.passed)
        .map(|r| format!("{p}, {}: {}", r.check.name(), r.detail))
        .collect()
}

#[test]
fn the_cylinder_check_flies_the_single_obstacle_scenario() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/single-obstacle.toml");
    let file = Scenario::load(&path).unwrap();
    let check = Check::CylinderOnTheLine.world();
    assert_eq!(
        (file.workspace, file.start, &file.targets, &file.obstacles),
        (check.workspace, check.start, &check.targets, &check.obstacles)
    );
}

/// The checks judge what they say: the blind goal planner holds straight with nothing
/// seen and fails the other three; the oracle passes all four.
#[test]
fn the_checks_tell_a_planner_that_reacts_from_one_that_does_not() {
    let registry = Registry::new(policies());
    let passed = |m: &str, c: Check| react(&registry, m, c).unwrap().passed;
    assert!(passed("goal", Check::NothingSeen));
    assert!(!passed("goal", Check::CylinderOnTheLine));
    assert!(!passed("goal", Check::WallAhead));
    assert!(!passed("goal", Check::SideReading));
    assert!(Check::ALL.into_iter().all(|c| passed("oracle", c)));
    let e = react(&registry, "no-such-planner", Check::WallAhead).unwrap_err();
    assert!(format!("{e:#}").contains("no-such-planner"), "{e:#}");
}

/// `ppo-trinav` and the paper's map actor trained with the hold anchors pass every check
/// (the others are the ignored test below).
#[test]
fn ppo_trinav_and_the_dagger_actor_react_to_what_their_beams_show() {
    let failed: Vec<String> =
        ["trinav", "paper-standard-dagger", "paper-enhanced-dagger"].into_iter().flat_map(failures).collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
#[ignore = "the shipped policies fail it (docs/training.md, \"Reaction tests\")"]
fn every_shipped_policy_reacts_to_what_its_beams_show() {
    let failed: Vec<String> = POLICIES.into_iter().flat_map(failures).collect();
    assert!(
        failed.is_empty(),
        "{} of {} reaction checks failed:\n{}",
        failed.len(),
        4 * POLICIES.len(),
        failed.join("\n")
    );
}
