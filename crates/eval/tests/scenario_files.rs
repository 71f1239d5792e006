//! `trinav eval --scenarios`: methods flown on scenario files instead of the suite. Every
//! (file, target, repeat) is one instance, identical for every method; rows carry the file
//! and the repeat, resume like suite rows, and summarise per file.

use std::path::{Path, PathBuf};
use trinav_eval::registry::Registry;
use trinav_eval::runner::{file_instances, read_rows, run_eval, EvalSpec, Files, Instance, World};
use trinav_eval::summary::{summarise, to_csv, to_markdown, Cell};
use trinav_sim::{DynamicsKind, Scenario, Termination};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn files(names: &[&str]) -> Files {
    names
        .iter()
        .map(|n| (n.to_string(), Scenario::load(&repo().join(n)).unwrap_or_else(|e| panic!("{n}: {e}"))))
        .collect()
}

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trinav-scenario-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d.join("episodes.csv")
}

#[test]
fn scenario_files_are_flown_summarised_and_resumed() {
    let files = files(&["scenarios/single-obstacle.toml", "scenarios/avoid-gate/gate-1.toml"]);
    let spec = EvalSpec {
        methods: vec!["mpc".into(), "goal".into()],
        instances: file_instances(&files, None, 2).unwrap(),
        files,
        dynamics: DynamicsKind::Kinematic,
        sensor_noise: false,
        command_latency_s: None,
    };
    // Two files x one target x two repeats.
    assert_eq!(spec.instances.len(), 4);
    let registry = Registry::new(repo().join("policies"));
    let csv = out("flown");
    let rows = run_eval(&spec, &registry, &csv, &|| {}).unwrap();
    assert_eq!(rows.len(), 8);
    for r in &rows {
        let World::File { scenario, .. } = &r.instance.world else { panic!("a suite row: {r:?}") };
        // MPC goes around the cylinder on the line; the blind goal seeker hits it.
        let want = if r.method == "mpc" { Termination::Success } else { Termination::Collision };
        assert_eq!(r.outcome, want, "{} on {scenario}", r.method);
    }
    // Noise off: the two repeats are the same episode.
    let steps: Vec<usize> = rows.iter().filter(|r| r.method == "mpc").map(|r| r.steps).collect();
    assert_eq!(steps[0], steps[1]);

    // The CSV holds the file and the repeat, and leaves the suite columns empty.
    let text = std::fs::read_to_string(&csv).unwrap();
    let line = text.lines().find(|l| l.starts_with("mpc,") && l.contains("gate-1")).unwrap();
    assert!(line.starts_with("mpc,,,,,0,success,"), "{line}");
    assert!(
        line.ends_with(",scenarios/avoid-gate/gate-1.toml,0")
            || line.ends_with(",scenarios/avoid-gate/gate-1.toml,1")
    );

    // Resume: a rerun reads the rows back and flies nothing new.
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let again = run_eval(&spec, &registry, &csv, &|| {
        ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(ran.into_inner(), 0);
    assert_eq!(again, rows);
    assert_eq!(read_rows(&csv).unwrap().len(), 8);

    // One summary row per (method, file), files named in CSV and Markdown.
    let cells = summarise(&rows, &["mpc".into(), "goal".into()]);
    assert_eq!(cells.len(), 4);
    assert_eq!(cells[0].cell, Cell::File("scenarios/avoid-gate/gate-1.toml".into()));
    assert_eq!((cells[0].method.as_str(), cells[0].successes, cells[0].episodes), ("mpc", 2, 2));
    let sum = to_csv(&cells);
    assert!(sum.lines().nth(1).unwrap().starts_with("mpc,,,2,2,1,"), "{sum}");
    assert!(sum.lines().nth(1).unwrap().ends_with(",scenarios/avoid-gate/gate-1.toml"), "{sum}");
    let md = to_markdown(&cells, None);
    assert!(
        md.contains("#### Scenario files") && md.contains("| scenarios/single-obstacle.toml | goal | 0.0"),
        "{md}"
    );
}

#[test]
fn repeats_differ_in_seed_and_the_seed_follows_the_base_name() {
    let inst = |s: &str, repeat: u32, target: usize| Instance {
        world: World::File { scenario: s.into(), repeat },
        target,
    };
    let a = inst("scenarios/a.toml", 0, 0);
    assert_eq!(a.sim_seed(), inst("./elsewhere/a.toml", 0, 0).sim_seed());
    assert_ne!(a.sim_seed(), inst("scenarios/a.toml", 1, 0).sim_seed());
    assert_ne!(a.sim_seed(), inst("scenarios/a.toml", 0, 1).sim_seed());
    assert_ne!(a.sim_seed(), inst("scenarios/b.toml", 0, 0).sim_seed());
    // Suite seeds are what they were before scenario files existed (shipped results depend
    // on them).
    assert_eq!(
        Instance::suite(trinav_sim::Suite::Dense, trinav_sim::SuiteSize::S5, trinav_sim::Level::High, 3, 1)
            .sim_seed(),
        SUITE_5_HIGH_3_1
    );
}

/// `Instance::sim_seed` of (5 x 5, high, layout 3, target 1) as computed before scenario
/// files were added.
const SUITE_5_HIGH_3_1: u64 = 6_930_794_038_093_285_183;

#[test]
fn a_file_with_fewer_targets_than_asked_is_refused_by_name() {
    let files = files(&["scenarios/single-obstacle.toml"]);
    let e = file_instances(&files, Some(2), 1).unwrap_err().to_string();
    assert!(e.contains("--targets") && e.contains("single-obstacle.toml") && e.contains("1..=1"), "{e}");
    assert_eq!(file_instances(&files, Some(1), 3).unwrap().len(), 3);
}
