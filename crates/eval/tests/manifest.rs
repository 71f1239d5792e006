//! Result manifests: a folder's rows are never reused under settings other than the ones
//! they were flown with (noise, dynamics, policy weights, suite rules, planner configs),
//! and the refusal names each difference.

use std::path::{Path, PathBuf};
use trinav_eval::manifest::{claim, read, Manifest, MANIFEST_FILE};
use trinav_eval::registry::Registry;
use trinav_eval::runner::{instances, run_eval, EvalSpec, Files};
use trinav_sim::{DynamicsKind, Level, Suite};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trinav-manifest-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn spec(methods: &[&str], suite: Suite) -> EvalSpec {
    EvalSpec {
        methods: methods.iter().map(|m| m.to_string()).collect(),
        instances: instances(suite, &[trinav_sim::SuiteSize::S5], &[Level::Low], 0, 1, 1),
        files: Files::new(),
        dynamics: DynamicsKind::Kinematic,
        sensor_noise: true,
        command_latency_s: None,
    }
}

fn refusal(d: &Path, m: &Manifest) -> String {
    format!("{:#}", claim(d, m, false).expect_err("a changed setting must be refused"))
}

#[test]
fn a_changed_noise_or_dynamics_setting_is_refused_by_name() {
    let reg = Registry::new(repo().join("policies"));
    let d = dir("settings");
    let base = spec(&["goal"], Suite::Paper);
    claim(&d, &Manifest::of(&base, &reg).unwrap(), false).unwrap();
    let quiet = EvalSpec { sensor_noise: false, ..base.clone() };
    let e = refusal(&d, &Manifest::of(&quiet, &reg).unwrap());
    assert!(e.contains("sensor_noise: true -> false") && e.contains("--restart"), "{e}");
    let quad = EvalSpec { dynamics: DynamicsKind::Quadrotor, ..base.clone() };
    let e = refusal(&d, &Manifest::of(&quad, &reg).unwrap());
    assert!(e.contains("dynamics: \"kinematic\" -> \"quadrotor\""), "{e}");
    let late = EvalSpec { command_latency_s: Some(0.05), ..base.clone() };
    let e = refusal(&d, &Manifest::of(&late, &reg).unwrap());
    assert!(e.contains("command_latency_s: null -> 0.05"), "{e}");
    // The same settings resume; --restart starts the folder over under the new ones.
    claim(&d, &Manifest::of(&base, &reg).unwrap(), false).unwrap();
    claim(&d, &Manifest::of(&quad, &reg).unwrap(), true).unwrap();
    assert_eq!(read(&d.join(MANIFEST_FILE)).unwrap().unwrap().dynamics, "quadrotor");
}

#[test]
fn replaced_policy_weights_at_the_same_path_are_refused() {
    let d = dir("weights");
    let pol = d.join("policy");
    std::fs::create_dir_all(&pol).unwrap();
    for f in ["model.json", "model.safetensors"] {
        std::fs::copy(repo().join("policies/paper-nomap").join(f), pol.join(f)).unwrap();
    }
    let method = format!("policy:{}", pol.display());
    let reg = Registry::new(repo().join("policies"));
    let s = spec(&[&method], Suite::Paper);
    let out = d.join("out");
    claim(&out, &Manifest::of(&s, &reg).unwrap(), false).unwrap();
    // Another policy's weights copied over this one's: same path, other digest.
    std::fs::copy(
        repo().join("policies/paper-nomap-sshape/model.safetensors"),
        pol.join("model.safetensors"),
    )
    .unwrap();
    let e = refusal(&out, &Manifest::of(&s, &reg).unwrap());
    assert!(e.contains(&format!("methods.{method}.model.safetensors")), "{e}");
}

#[test]
fn rows_of_one_suite_are_never_reported_for_another() {
    let reg = Registry::new(repo().join("policies"));
    let d = dir("suites");
    let csv = d.join("episodes.csv");
    let paper = spec(&["goal"], Suite::Paper);
    claim(&d, &Manifest::of(&paper, &reg).unwrap(), false).unwrap();
    let a = run_eval(&paper, &reg, &csv, &|| {}).unwrap();
    // Another suite in the same folder is a different set of instances: flown, not reused.
    let dense = spec(&["goal"], Suite::Dense);
    claim(&d, &Manifest::of(&dense, &reg).unwrap(), false).unwrap();
    let flown = std::sync::atomic::AtomicUsize::new(0);
    let b = run_eval(&dense, &reg, &csv, &|| {
        flown.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(flown.into_inner(), 1);
    assert_ne!(a[0].instance, b[0].instance);
    assert!(std::fs::read_to_string(&csv).unwrap().contains(",dense,5,low,0,0,"));
    // Rules of the same suite that differ from the ones the rows were flown with (a new
    // fit) are refused, naming the rule.
    let path = d.join(MANIFEST_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["suites"]["paper"]["5"]["target_ring"] = serde_json::json!(0.5);
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    let e = refusal(&d, &Manifest::of(&paper, &reg).unwrap());
    assert!(e.contains("suites.paper.5.target_ring: 0.5 ->"), "{e}");
}

#[test]
fn a_planner_config_file_is_part_of_the_manifest() {
    let d = dir("config");
    let cfg = d.join("dwa.toml");
    std::fs::write(&cfg, "samples = 21\n").unwrap();
    let method = format!("dwa:{}", cfg.display());
    let reg = Registry::new(repo().join("policies"));
    let s = spec(&[&method], Suite::Paper);
    let out = d.join("out");
    claim(&out, &Manifest::of(&s, &reg).unwrap(), false).unwrap();
    std::fs::write(&cfg, "samples = 31\n").unwrap();
    let e = refusal(&out, &Manifest::of(&s, &reg).unwrap());
    assert!(e.contains(&format!("methods.{method}.config")), "{e}");
}

#[test]
fn adding_a_method_resumes_and_the_manifest_keeps_both() {
    let reg = Registry::new(repo().join("policies"));
    let d = dir("union");
    claim(&d, &Manifest::of(&spec(&["goal"], Suite::Paper), &reg).unwrap(), false).unwrap();
    claim(&d, &Manifest::of(&spec(&["mpc"], Suite::Paper), &reg).unwrap(), false).unwrap();
    let m = read(&d.join(MANIFEST_FILE)).unwrap().unwrap();
    assert_eq!(m.methods.keys().collect::<Vec<_>>(), ["goal", "mpc"]);
    // Inside one method's entry every key counts: a file it reads that the old run did
    // not is a difference.
    let mut other = Manifest::of(&spec(&["mpc"], Suite::Paper), &reg).unwrap();
    other.methods.get_mut("mpc").unwrap().insert("config x.toml".into(), "ab".into());
    let e = refusal(&d, &other);
    assert!(e.contains("methods.mpc.config x.toml: (absent) -> \"ab\""), "{e}");
}

#[test]
fn foreign_unreadable_or_missing_manifests_are_refused_clearly() {
    let reg = Registry::new(repo().join("policies"));
    let m = Manifest::of(&spec(&["goal"], Suite::Paper), &reg).unwrap();
    let d = dir("foreign");
    std::fs::write(d.join(MANIFEST_FILE), "{\"format\": \"something-else\"}").unwrap();
    let e = refusal(&d, &m);
    assert!(e.contains("not a trinav manifest") && e.contains(MANIFEST_FILE), "{e}");
    std::fs::write(d.join(MANIFEST_FILE), "not json").unwrap();
    assert!(refusal(&d, &m).contains("not JSON"));
    // Rows without a manifest (an older trinav's folder) cannot be trusted either.
    let d = dir("old");
    std::fs::write(d.join("episodes.csv"), "method\n").unwrap();
    let e = refusal(&d, &m);
    assert!(e.contains("has no manifest.json"), "{e}");
    // Unknown methods fail before anything is written.
    let e = format!("{:#}", Manifest::of(&spec(&["mpc", "bogus"], Suite::Paper), &reg).unwrap_err());
    assert!(e.contains("unknown method `bogus`"), "{e}");
}
