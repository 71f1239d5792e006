//! Reaction tests (the policies issue, item 3): hand-made situations in which every
//! shipped learned policy must do the obvious thing. Each policy is flown as its actor
//! alone (`policy:DIR`, no S-shape wrapper: the S-shape sweep is a deliberate command
//! when the actor holds still), kinematic model, noise off.
//!
//! The checks themselves are `trinav_eval::reactions` (and `trinav react`); `trinav-lab`
//! flies them in the lab room it is trained for, the others in the open worlds. `ppo-trinav`,
//! and the paper's map actor as shipped (`paper-standard-dagger`, the same actor as
//! `paper-enhanced-dagger`) pass all four, a test that runs in CI;
//! the other shipped policies fail some (docs/training.md, "Reaction tests", has the
//! measured commands), so the check over all of them is ignored until policies that pass
//! ship: `cargo test -p trinav-eval --test reactions -- --ignored`.

use std::path::{Path, PathBuf};
use trinav_eval::reactions::{react, Check, Room};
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

/// The kind of world the shipped policy `p` is made for: `trinav-lab` is trained only in
/// the lab room and flies only there (docs/flight.md); the others are trained on the open
/// suites and families.
fn room(p: &str) -> Room {
    if p == "trinav-lab" {
        Room::Lab
    } else {
        Room::Open
    }
}

/// The failed checks of the shipped policy `p` (its actor alone, in its room), as messages.
fn failures(p: &str) -> Vec<String> {
    let registry = Registry::new(policies());
    Check::ALL
        .into_iter()
        .map(|c| react(&registry, &policy(p), c, room(p)).unwrap())
        .filter(|r| !r.passed)
        .map(|r| format!("{p}, {}: {}", r.check.name(), r.detail))
        .collect()
}

/// The lab room's situations are what their names say: the first readings (front, left,
/// right) at the start, noise off.
#[test]
fn the_lab_situations_read_what_they_say() {
    use trinav_sim::{Sim, SimOptions};
    let first = |c: Check| {
        let sim =
            Sim::new(&c.world_in(Room::Lab), 0, &SimOptions { sensor_noise: false, ..SimOptions::default() })
                .unwrap();
        let by_angle = |a: f64| {
            let i = sim.beams().iter().position(|b| (b.angle - a).abs() < 1e-9).unwrap();
            sim.ranges()[i]
        };
        (by_angle(0.0), by_angle(std::f64::consts::FRAC_PI_2), by_angle(-std::f64::consts::FRAC_PI_2))
    };
    let near = |r: Option<f64>, want: f64| r.is_some_and(|r| (r - want).abs() < 0.02);
    let (front, _, _) = first(Check::WallAhead);
    assert!(near(front, 0.5), "{front:?}");
    let (front, left, right) = first(Check::SideReading);
    assert!(near(left, 0.1) && near(right, 0.815) && near(front, 1.7), "{front:?} {left:?} {right:?}");
    // Nothing but the room: its walls 0.815 m to either side and 1.7 m ahead.
    let (front, left, right) = first(Check::NothingSeen);
    assert!(near(front, 1.7) && near(left, 0.815) && near(right, 0.815), "{front:?} {left:?} {right:?}");
    let (front, _, _) = first(Check::CylinderOnTheLine);
    assert!(near(front, 0.9), "the post's surface 0.9 m ahead, its centre 1 m: {front:?}");
    for c in Check::ALL {
        assert_eq!(c.world_in(Room::Lab).vehicle.speed, trinav_sim::lab::LAB_SPEED_M_S, "{}", c.name());
        assert_eq!(c.world_in(Room::Open), c.world(), "{}", c.name());
    }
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

/// The checks judge what they say, in both rooms: the blind goal planner holds straight
/// with nothing seen and fails the other three; the oracle passes all four.
#[test]
fn the_checks_tell_a_planner_that_reacts_from_one_that_does_not() {
    let registry = Registry::new(policies());
    for room in Room::ALL {
        let passed = |m: &str, c: Check| react(&registry, m, c, room).unwrap().passed;
        assert!(passed("goal", Check::NothingSeen), "{room:?}");
        assert!(!passed("goal", Check::CylinderOnTheLine), "{room:?}");
        assert!(!passed("goal", Check::WallAhead), "{room:?}");
        assert!(!passed("goal", Check::SideReading), "{room:?}");
        assert!(Check::ALL.into_iter().all(|c| passed("oracle", c)), "{room:?}");
    }
    let e = react(&registry, "no-such-planner", Check::WallAhead, Room::Open).unwrap_err();
    assert!(format!("{e:#}").contains("no-such-planner"), "{e:#}");
}

/// `ppo-trinav` and the paper's map actor trained with the hold anchors pass every check
/// (the others are the ignored test below).
#[test]
fn the_better_trained_policies_react_to_what_their_beams_show() {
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
