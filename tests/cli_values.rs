//! Options with a fixed set of values, as a user mistypes them: clap refuses the value
//! naming the option and listing the allowed ones, and `--help` lists them up front.

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_trinav");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

/// Runs `args` (one bad value), expects a usage error that names `option` and lists `allowed`.
fn refused(args: &[&str], option: &str, allowed: &str) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(&format!("for '{option}")), "{args:?} should name {option}: {err}");
    assert!(err.contains(&format!("[possible values: {allowed}]")), "{args:?} should list {allowed}: {err}");
}

#[test]
fn a_bad_value_is_refused_naming_the_option_and_the_allowed_values() {
    refused(&["eval", "--levels", "low,extreme"], "--levels", "none, low, moderate, high");
    refused(&["eval", "--sizes", "7"], "--sizes", "5, 20");
    refused(&["eval", "--noise", "maybe"], "--noise", "on, off");
    refused(&["eval", "--dynamics", "hover"], "--dynamics", "kinematic, quadrotor");
    refused(
        &["eval", "--suite", "forrest"],
        "--suite",
        "paper, paper-v1, dense, forest, walls, arena, traffic, mixed",
    );
    refused(&["simulate", "--noise", "of"], "--noise", "on, off");
    refused(&["scenario", "--level", "hi"], "--level", "none, low, moderate, high");
    refused(&["scenario", "--size", "10"], "--size", "5, 20");
    refused(&["grid", "--trace", "t.jsonl", "--out", "g", "--mode", "quick"], "--mode", "faithful, fast");
    refused(
        &["reproduce", "--suite", "papers"],
        "--suite",
        "paper, paper-v1, dense, forest, walls, arena, traffic, mixed",
    );
    let o = run(&["train", "--preset", "paper-standrad"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("for '--preset") && err.contains("paper-standard") && err.contains("pendulum"),
        "{err}"
    );
    let o = run(&["sitl", "--scenario", "s.toml", "--bind", "localhost:1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("invalid value 'localhost:1' for '--bind <BIND>'"), "{err}");
}

#[test]
fn help_lists_the_allowed_values() {
    let o = run(&["eval", "-h"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{help}");
    for values in ["none, low, moderate, high", "5, 20", "on, off", "kinematic, quadrotor"] {
        assert!(help.contains(&format!("[possible values: {values}]")), "{values} missing: {help}");
    }
    let o = run(&["grid", "-h"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("[possible values: faithful, fast]"));
}

#[test]
fn react_prints_the_checks_and_refuses_an_unknown_planner_by_name() {
    let o = run(&["react", "--methods", "goal,oracle"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("| goal | FAIL") && out.contains("| oracle | pass"), "{out}");
    assert!(out.contains("3 of 8 checks failed"), "{out}");
    let strict = run(&["react", "--methods", "goal", "--strict"]);
    assert!(!strict.status.success());
    let o = run(&["react", "--methods", "oracle,bogus"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--methods: `bogus`"), "{err}");
    assert!(o.stdout.is_empty(), "nothing flown before the names are checked");
}

#[test]
fn react_flies_the_lab_room_and_refuses_an_unknown_room_naming_the_allowed_ones() {
    let o = run(&["react", "--room", "lab", "--methods", "oracle,goal"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("| oracle | pass") && out.contains("3 of 8 checks failed"), "{out}");
    let o = run(&["react", "--room", "hall", "--methods", "oracle"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("'--room") && err.contains("allowed: open, lab"), "{err}");
}

#[test]
fn scenario_writes_a_random_lab_room_by_seed() {
    let o = run(&["scenario", "--lab", "--seed", "1000"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("name = \"lab-random-1000\""), "{text}");
    assert_eq!(run(&["scenario", "--lab", "--seed", "1000"]).stdout, o.stdout, "seeded");
    assert_ne!(run(&["scenario", "--lab", "--seed", "1001"]).stdout, o.stdout);
    let o = run(&["scenario", "--lab", "--training"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
}
