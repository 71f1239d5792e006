//! Result manifests: everything that decides an evaluation's episodes, written beside its
//! CSV, so rows are never reused under settings that differ from the ones they were
//! flown with.
//!
//! A manifest records the binary's version and source revision, the vehicle model, sensor
//! noise, the rules of every suite (and size) its instances come from, a digest of each
//! scenario file, and for each method the digests of the files it reads (policy weights
//! and sidecar, planner configs). [`claim`] compares a directory's manifest with the new
//! run's and refuses to resume when any shared entry differs, naming each difference.
//! Methods, suites and files that only one side has are not differences: adding a method
//! or a suite cell to a folder is a resume, and the manifest becomes the union.

use crate::runner::{EvalSpec, PlannerFactory, Sources, World};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use trinav_sim::SuiteDescription;

/// File name of the manifest inside an output directory.
pub const MANIFEST_FILE: &str = "manifest.json";
const FORMAT: &str = "trinav-eval-manifest";
const FORMAT_VERSION: u32 = 1;

/// Hex SHA-256 of a file's bytes.
pub fn sha256_file(path: &Path) -> Result<String> {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

/// The binary's version: the crate version and the source revision it was built from.
pub fn binary_version() -> String {
    format!("{} ({})", env!("CARGO_PKG_VERSION"), env!("TRINAV_SOURCE_REV"))
}

/// What decides an evaluation's episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Always `trinav-eval-manifest`.
    pub format: String,
    /// Manifest layout version.
    pub format_version: u32,
    /// [`binary_version`] of the binary that flew the rows.
    pub trinav: String,
    /// Vehicle model.
    pub dynamics: String,
    /// Sensor noise on or off.
    pub sensor_noise: bool,
    /// Command latency replacing every scenario's (s); `None`: each scenario's own.
    #[serde(default)]
    pub command_latency_s: Option<f64>,
    /// Suite -> size -> what generates its cells (placement rules, or a family's
    /// parameters and generator revision), for the suites the instances use.
    pub suites: BTreeMap<String, BTreeMap<String, SuiteDescription>>,
    /// Scenario file (as given) -> SHA-256 of its bytes.
    pub scenario_files: BTreeMap<String, String>,
    /// Method -> what decides its behaviour ([`PlannerFactory::sources`]).
    pub methods: BTreeMap<String, Sources>,
}

impl Manifest {
    /// The manifest of `spec` with methods resolved by `factory`.
    pub fn of(spec: &EvalSpec, factory: &dyn PlannerFactory) -> Result<Self> {
        let mut suites: BTreeMap<String, BTreeMap<String, SuiteDescription>> = BTreeMap::new();
        for inst in &spec.instances {
            if let World::Suite { suite, size, .. } = &inst.world {
                suites
                    .entry(suite.to_string())
                    .or_default()
                    .insert(size.to_string(), suite.description(*size));
            }
        }
        let mut scenario_files = BTreeMap::new();
        for name in spec.files.keys() {
            scenario_files.insert(name.clone(), sha256_file(Path::new(name))?);
        }
        let mut methods = BTreeMap::new();
        for m in &spec.methods {
            methods.insert(m.clone(), factory.sources(m).with_context(|| format!("method `{m}`"))?);
        }
        Ok(Self {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            trinav: binary_version(),
            dynamics: spec.dynamics.to_string(),
            sensor_noise: spec.sensor_noise,
            command_latency_s: spec.command_latency_s,
            suites,
            scenario_files,
            methods,
        })
    }

    /// Every entry both manifests have and that differs, as `path: old -> new`.
    pub fn differences(&self, new: &Manifest) -> Vec<String> {
        let mut out = Vec::new();
        let (a, b) = (serde_json::to_value(self), serde_json::to_value(new));
        if let (Ok(a), Ok(b)) = (a, b) {
            diff("", &a, &b, &mut out);
        }
        out
    }

    /// This manifest with `new`'s entries added (for the entries both have, they agree).
    fn union(&self, new: &Manifest) -> Manifest {
        let mut m = new.clone();
        for (k, v) in &self.suites {
            let e = m.suites.entry(k.clone()).or_default();
            for (size, r) in v {
                e.entry(size.clone()).or_insert_with(|| r.clone());
            }
        }
        for (k, v) in &self.scenario_files {
            m.scenario_files.entry(k.clone()).or_insert_with(|| v.clone());
        }
        for (k, v) in &self.methods {
            m.methods.entry(k.clone()).or_insert_with(|| v.clone());
        }
        m
    }
}

/// Maps whose entries are compared only where both sides have them: methods, scenario
/// files, suites, and each suite's sizes. Inside an entry every key counts (a method
/// that gains a config file differs).
fn is_open(path: &str) -> bool {
    matches!(path, "suites" | "scenario_files" | "methods")
        || path.strip_prefix("suites.").is_some_and(|rest| !rest.contains('.'))
}

fn diff(path: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let open = is_open(path);
            for (k, va) in x {
                let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                match y.get(k) {
                    Some(vb) => diff(&p, va, vb, out),
                    None if open => {}
                    None => out.push(format!("{p}: {va} -> (absent)")),
                }
            }
            for (k, vb) in y {
                if !x.contains_key(k) && !open {
                    let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                    out.push(format!("{p}: (absent) -> {vb}"));
                }
            }
        }
        _ if a != b => out.push(format!("{path}: {a} -> {b}")),
        _ => {}
    }
}

/// Files an evaluation writes into its directory; `--restart` removes them.
const RESULT_FILES: [&str; 4] = ["episodes.csv", "summary.csv", "summary.md", MANIFEST_FILE];

/// Claims `dir` for the run described by `new`: with `restart`, removes the previous
/// results first; otherwise refuses when `dir` holds results whose manifest differs from
/// `new` (naming each difference), is unreadable or foreign, or is missing while rows
/// exist. Then writes the (merged) manifest atomically.
pub fn claim(dir: &Path, new: &Manifest, restart: bool) -> Result<()> {
    let path = dir.join(MANIFEST_FILE);
    if restart {
        for f in RESULT_FILES {
            let p = dir.join(f);
            if p.exists() {
                std::fs::remove_file(&p).with_context(|| format!("--restart: removing {}", p.display()))?;
            }
        }
    }
    let merged = match read(&path)? {
        None => {
            let rows = dir.join("episodes.csv");
            anyhow::ensure!(
                !rows.exists(),
                "{} has no {MANIFEST_FILE} (written by an older trinav), so what its rows were flown with is \
                 unknown; pass --restart to start the folder over or choose another --out",
                rows.display()
            );
            new.clone()
        }
        Some(old) => {
            let d = old.differences(new);
            anyhow::ensure!(
                d.is_empty(),
                "{} holds results flown with other settings, so they cannot be resumed:\n  {}\npass --restart to \
                 start the folder over, or choose another --out",
                dir.display(),
                d.join("\n  ")
            );
            old.union(new)
        }
    };
    trinav_core::io::write_atomic(&path, serde_json::to_string_pretty(&merged)?.as_bytes())?;
    Ok(())
}

/// Reads a manifest; `None` when there is none. A file that is not a trinav manifest of
/// this layout is an error that names it.
pub fn read(path: &Path) -> Result<Option<Manifest>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    let v: Value = serde_json::from_str(&text).with_context(|| {
        format!("{}: not a trinav manifest (not JSON); pass --restart to start over", path.display())
    })?;
    anyhow::ensure!(
        v.get("format").and_then(Value::as_str) == Some(FORMAT),
        "{}: not a trinav manifest (its `format` is not `{FORMAT}`); pass --restart to start over",
        path.display()
    );
    anyhow::ensure!(
        v.get("format_version").and_then(Value::as_u64) == Some(u64::from(FORMAT_VERSION)),
        "{}: manifest layout version {} is not this build's ({FORMAT_VERSION}); pass --restart to start over",
        path.display(),
        v.get("format_version").map_or("?".to_string(), |x| x.to_string())
    );
    serde_json::from_value(v).map(Some).with_context(|| format!("{}: malformed manifest", path.display()))
}
