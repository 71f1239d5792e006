//! `trinav calibrate`: fits the unstated layout rules of the suite to the paper's
//! published path lengths and clearances.
//!
//! The paper gives, for every cell and method, the mean ± std of path length and of
//! clearance (mean distance to the nearest obstacle centre). Those are properties of its
//! worlds more than of its methods. A [`Space`] names a base rule set and, for some
//! [`SuiteRules`] fields, lists of values; every combination (the cartesian product) is a
//! candidate. Each candidate's cells (the space's levels of one size, all four unless it
//! lists some) are generated on calibration layout seeds (5000 and up by default: disjoint
//! from the test layouts 0-95 and the validation layouts 1000-1047), flown by the listed
//! methods, and compared with
//! the paper's rows for those methods. The score uses the first method (MPC, the paper's
//! baseline) against the targets:
//!
//! | residual | cells | tolerance |
//! |---|---|---|
//! | clearance mean | low, moderate, high | ±10 % |
//! | path length mean | none | ±7 % |
//! | path length std | none | ±30 % |
//!
//! score = sum over residuals of (relative error / tolerance)^2; a candidate passes when
//! every relative error is within its tolerance. Results go to `candidates.jsonl` one
//! candidate at a time, so an interrupted search resumes, and `report.md` ranks them.

use crate::paper;
use crate::reproduce::tables::paper_method;
use crate::runner::{fly, EpisodeProgress, EpisodeRow, Instance, PlannerFactory};
use crate::summary::{summarise, Cell};
use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;
use trinav_sim::suite::cell_with_rules;
use trinav_sim::suite_rules::ByLevel;
use trinav_sim::{DynamicsKind, Level, Suite, SuiteRules, SuiteSize};

/// Relative tolerance of the clearance means of the congested cells.
pub const CLEARANCE_TOL: f64 = 0.10;
/// Relative tolerance of the empty cell's path-length mean.
pub const PATH_MEAN_TOL: f64 = 0.07;
/// Relative tolerance of the empty cell's path-length std.
pub const PATH_STD_TOL: f64 = 0.30;

fn default_first_layout() -> u64 {
    5000
}
fn default_targets() -> usize {
    8
}
/// A suite size written as whole metres (`size = 5`).
fn suite_size_m<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<SuiteSize, D::Error> {
    let m = u32::deserialize(d)?;
    SuiteSize::try_from(m).map_err(|e| serde::de::Error::custom(format!("size: {e}")))
}

fn default_levels() -> Vec<Level> {
    Level::ALL.to_vec()
}

fn default_methods() -> Vec<String> {
    vec!["mpc".into(), "ppo-nomap".into()]
}

/// A parameter space to search (a TOML file; `configs/calibrate/`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Space {
    /// World size, 5 or 20 (m; an integer in the file).
    #[serde(deserialize_with = "suite_size_m")]
    pub size: SuiteSize,
    /// Rules the listed values override.
    pub base: Suite,
    /// Layout seeds per cell.
    pub layouts: u64,
    /// First layout seed (default 5000).
    #[serde(default = "default_first_layout")]
    pub first_layout: u64,
    /// Targets flown per layout, from the first (default 8, all).
    #[serde(default = "default_targets")]
    pub targets: usize,
    /// Methods flown; the first is scored (default mpc, ppo-nomap).
    #[serde(default = "default_methods")]
    pub methods: Vec<String>,
    /// Levels flown and scored (default all four). One level alone fits a rule that
    /// only it depends on, such as its field extent, at a quarter of the cost.
    #[serde(default = "default_levels")]
    pub levels: Vec<Level>,
    /// `SuiteRules` field -> values to try.
    pub values: BTreeMap<String, Vec<toml::Value>>,
}

/// One candidate: the values it sets and the rules they make.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// `field=value` pairs, comma-separated, in field order: the candidate's key.
    pub key: String,
    /// The rules.
    pub rules: SuiteRules,
}

impl Space {
    /// Reads and checks a space file; errors name the file and the field.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let s: Space = toml::from_str(&text).with_context(|| format!("{}", path.display()))?;
        s.check().with_context(|| format!("{}", path.display()))?;
        Ok(s)
    }

    fn check(&self) -> Result<()> {
        anyhow::ensure!(self.layouts >= 1, "layouts: 0 is out of range (allowed: at least 1)");
        anyhow::ensure!(
            (1..=64).contains(&self.targets),
            "targets: {} is out of range (allowed: 1..=64)",
            self.targets
        );
        anyhow::ensure!(!self.methods.is_empty(), "methods: at least one method is required");
        anyhow::ensure!(!self.levels.is_empty(), "levels: at least one level is required");
        for (i, l) in self.levels.iter().enumerate() {
            anyhow::ensure!(!self.levels[..i].contains(l), "levels: `{l}` is listed twice");
        }
        Ok(())
    }

    /// The levels flown, joined by `sep`.
    fn level_names(&self, sep: &str) -> String {
        self.levels.iter().map(|l| l.to_string()).collect::<Vec<_>>().join(sep)
    }

    /// Every combination of the listed values, each validated. An empty space (no field,
    /// or a field with no values) is an error, as is a field that is not a suite rule.
    pub fn candidates(&self) -> Result<Vec<Candidate>> {
        anyhow::ensure!(
            !self.values.is_empty() && self.values.values().all(|v| !v.is_empty()),
            "values: the parameter space is empty (list at least one value for at least one field)"
        );
        let rules = self.base.rules(self.size).with_context(|| {
            format!(
                "base: `{}` is a world family; calibrate fits the placement rules of paper or dense",
                self.base
            )
        })?;
        let base = serde_json::to_value(rules)?;
        let Value::Object(base) = base else { anyhow::bail!("suite rules are not a table") };
        // Every field, the optional ones included (they are left out of `base` when unset).
        let every =
            SuiteRules { field_frac_by_level: Some(ByLevel { low: 1.0, moderate: 1.0, high: 1.0 }), ..rules };
        let Value::Object(every) = serde_json::to_value(every)? else {
            anyhow::bail!("suite rules are not a table")
        };
        for k in self.values.keys() {
            anyhow::ensure!(
                every.contains_key(k) && k != "side_m",
                "values.{k}: not a suite rule that can be fitted; expected one of {}",
                every.keys().filter(|k| *k != "side_m").cloned().collect::<Vec<_>>().join(", ")
            );
        }
        let fields: Vec<(&String, &Vec<toml::Value>)> = self.values.iter().collect();
        let total: usize = fields.iter().map(|(_, v)| v.len()).product();
        let mut out = Vec::with_capacity(total);
        for mut i in 0..total {
            let mut obj = base.clone();
            let mut key = Vec::new();
            for (k, vals) in &fields {
                let v = &vals[i % vals.len()];
                i /= vals.len();
                obj.insert((*k).clone(), serde_json::to_value(v)?);
                key.push(format!("{k}={}", compact(v)));
            }
            let key = key.join(", ");
            let rules: SuiteRules = serde_json::from_value(Value::Object(obj))
                .with_context(|| format!("values: candidate `{key}`"))?;
            rules.validate().with_context(|| format!("values: candidate `{key}`"))?;
            out.push(Candidate { key, rules });
        }
        Ok(out)
    }
}

fn compact(v: &toml::Value) -> String {
    match v {
        toml::Value::Array(a) => format!("[{}]", a.iter().map(compact).collect::<Vec<_>>().join(" ")),
        toml::Value::Table(t) => {
            format!(
                "{{{}}}",
                t.iter().map(|(k, v)| format!("{k}={}", compact(v))).collect::<Vec<_>>().join(" ")
            )
        }
        v => v.to_string(),
    }
}

/// The numbers of one (method, level) cell that the fit compares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellStats {
    /// Method.
    pub method: String,
    /// Level.
    pub level: Level,
    /// Episodes.
    pub episodes: usize,
    /// Successes.
    pub successes: usize,
    /// Path length mean, std (m), successful episodes.
    pub path_length: Option<(f64, f64)>,
    /// Centre clearance mean, std (m), all episodes.
    pub clearance: Option<(f64, f64)>,
}

/// Flies every method of `space` on the cells of `rules` at its levels (noise on, kinematic model),
/// summarised as `trinav eval` does; `Ok(Err(reason))` when the rules cannot place every
/// obstacle of a level on some layout.
pub fn evaluate(
    space: &Space,
    rules: &SuiteRules,
    factory: &dyn PlannerFactory,
) -> Result<std::result::Result<Vec<CellStats>, String>> {
    let size = space.size;
    // Each layout once: the feasibility check and every (method, target) episode share it.
    let mut worlds = Vec::new();
    for &level in &space.levels {
        let (ns, nd) = level.counts(size);
        for seed in space.first_layout..space.first_layout + space.layouts {
            let sc = cell_with_rules(Suite::Paper, rules, size, level, seed);
            // Rules too tight for a level's obstacle count would leave obstacles out, and
            // flatter the clearance: such a candidate is infeasible.
            if sc.obstacles.len() < ns + nd {
                return Ok(Err(format!(
                    "infeasible: layout {seed} of {level} places {} of {} obstacles",
                    sc.obstacles.len(),
                    ns + nd
                )));
            }
            worlds.push((level, seed, sc));
        }
    }
    let mut jobs = Vec::new();
    for m in &space.methods {
        for (level, seed, sc) in &worlds {
            for t in 0..space.targets.min(rules.targets) {
                jobs.push((m.as_str(), Instance::suite(Suite::Paper, space.size, *level, *seed, t), sc));
            }
        }
    }
    let rows: Vec<EpisodeRow> = jobs
        .par_iter()
        .map(|(m, inst, sc)| fly(m, inst, sc, DynamicsKind::Kinematic, true, factory))
        .collect::<Result<_>>()?;
    Ok(Ok(summarise(&rows, &space.methods)
        .into_iter()
        .filter_map(|c| match c.cell {
            Cell::Suite { level, .. } => Some(CellStats {
                method: c.method,
                level,
                episodes: c.episodes,
                successes: c.successes,
                path_length: c.path_length,
                clearance: c.clearance,
            }),
            Cell::File(_) => None,
        })
        .collect()))
}

/// One compared number.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// Level of the cell.
    pub level: Level,
    /// `path mean`, `path std` or `clearance`.
    pub metric: &'static str,
    /// The paper's value.
    pub paper: f64,
    /// Ours.
    pub ours: f64,
    /// Relative tolerance.
    pub tol: f64,
}

impl Residual {
    /// (ours - paper) / paper.
    pub fn rel(&self) -> f64 {
        (self.ours - self.paper) / self.paper
    }
    /// Within tolerance.
    pub fn ok(&self) -> bool {
        self.rel().abs() <= self.tol
    }
}

/// The residuals of `method` against the paper's row of its method, for one size.
pub fn residuals(size: SuiteSize, cells: &[CellStats], method: &str) -> Vec<Residual> {
    let Some(pm) = paper_method(method) else { return Vec::new() };
    let table = paper::env_table(size);
    let mut out = Vec::new();
    for row in table.rows.iter().filter(|r| r.method == pm) {
        let Some(c) = cells.iter().find(|c| c.method == method && c.level == row.level) else { continue };
        if row.level == Level::None {
            if let Some((m, s)) = c.path_length {
                let p = row.metrics.path_length_m;
                out.push(Residual {
                    level: row.level,
                    metric: "path mean",
                    paper: p.mean,
                    ours: m,
                    tol: PATH_MEAN_TOL,
                });
                out.push(Residual {
                    level: row.level,
                    metric: "path std",
                    paper: p.std,
                    ours: s,
                    tol: PATH_STD_TOL,
                });
            }
        } else if let (Some(p), Some((m, _))) = (row.metrics.clearance_m, c.clearance) {
            out.push(Residual {
                level: row.level,
                metric: "clearance",
                paper: p.mean,
                ours: m,
                tol: CLEARANCE_TOL,
            });
        }
    }
    out
}

/// Sum of (relative error / tolerance)^2; infinite when nothing could be compared.
pub fn score(res: &[Residual]) -> f64 {
    if res.is_empty() {
        return f64::INFINITY;
    }
    res.iter().map(|r| (r.rel() / r.tol).powi(2)).sum()
}

/// One line of `candidates.jsonl`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct StoredCandidate {
    key: String,
    rules: SuiteRules,
    setup: String,
    cells: Vec<CellStats>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    infeasible: Option<String>,
}

/// What besides the rules decides a candidate's numbers; a stored result is reused only
/// when both agree.
fn setup(space: &Space) -> String {
    format!(
        "size {}, layouts {}+{}, targets {}, methods {}, levels {}, trinav {}",
        space.size,
        space.first_layout,
        space.layouts,
        space.targets,
        space.methods.join(" "),
        space.level_names(" "),
        crate::manifest::binary_version()
    )
}

fn read_stored(path: &Path) -> Result<BTreeMap<String, StoredCandidate>> {
    let mut out = BTreeMap::new();
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    for (i, line) in text.lines().enumerate() {
        let c: StoredCandidate = serde_json::from_str(line)
            .with_context(|| format!("{}:{}: not a calibration result line", path.display(), i + 1))?;
        out.insert(c.key.clone(), c);
    }
    Ok(out)
}

/// The outcome of a search.
#[derive(Debug, Clone)]
pub struct Search {
    /// Candidates with their cells and score, best first (infeasible ones last, with no
    /// cells and an infinite score).
    pub ranked: Vec<(Candidate, Vec<CellStats>, f64)>,
    /// Infeasible candidates and why.
    pub infeasible: Vec<(String, String)>,
    /// Candidates flown in this invocation (the rest came from `candidates.jsonl`).
    pub flown: usize,
}

/// Searches `space`, writing `out/candidates.jsonl` one candidate at a time (and resuming
/// from it: a candidate already there is not flown again) and `out/report.md` at the end.
/// `progress` counts candidates (one work unit each: every candidate flies the same
/// instances).
pub fn search(
    space: &Space,
    factory: &dyn PlannerFactory,
    out: &Path,
    progress: &dyn EpisodeProgress,
) -> Result<Search> {
    let candidates = space.candidates()?;
    let path = out.join("candidates.jsonl");
    let mut stored = read_stored(&path)?;
    let setup = setup(space);
    // Results of other rules or another setup are dropped from the file and flown again.
    stored.retain(|k, v| v.setup == setup && candidates.iter().any(|c| &c.key == k && c.rules == v.rules));
    let mut text = String::new();
    for v in stored.values() {
        text.push_str(&serde_json::to_string(v)?);
        text.push('\n');
    }
    let mut flown = 0;
    let todo = candidates.iter().filter(|c| !stored.contains_key(&c.key)).count();
    progress.begin(todo, todo as f64);
    for c in &candidates {
        if !stored.contains_key(&c.key) {
            let (cells, infeasible) = match evaluate(space, &c.rules, factory)? {
                Ok(cells) => (cells, None),
                Err(why) => (Vec::new(), Some(why)),
            };
            let line = StoredCandidate {
                key: c.key.clone(),
                rules: c.rules,
                setup: setup.clone(),
                cells,
                infeasible,
            };
            text.push_str(&serde_json::to_string(&line)?);
            text.push('\n');
            trinav_core::io::write_atomic(&path, text.as_bytes())?;
            stored.insert(c.key.clone(), line);
            flown += 1;
            progress.done(1.0);
        }
    }
    let scored = &space.methods[0];
    let infeasible: Vec<(String, String)> =
        stored.values().filter_map(|v| v.infeasible.clone().map(|w| (v.key.clone(), w))).collect();
    let mut ranked: Vec<(Candidate, Vec<CellStats>, f64)> = candidates
        .into_iter()
        .map(|c| {
            let cells = stored.remove(&c.key).map(|v| v.cells).unwrap_or_default();
            let s = score(&residuals(space.size, &cells, scored));
            (c, cells, s)
        })
        .collect();
    ranked.sort_by(|a, b| a.2.total_cmp(&b.2));
    let search = Search { ranked, infeasible, flown };
    trinav_core::io::write_atomic(&out.join("report.md"), report(space, &search).as_bytes())?;
    Ok(search)
}

/// The Markdown report of a search: the ranking and the best candidate against the paper.
pub fn report(space: &Space, s: &Search) -> String {
    let mut r = String::new();
    let n = space.layouts as usize * space.targets;
    let _ = writeln!(
        r,
        "### {0} x {0} m: {1} candidates, base `{2}`, levels {6}, layouts {3}-{4} x {5} targets ({n} episodes per cell and method)\n",
        space.size,
        s.ranked.len(),
        space.base,
        space.first_layout,
        space.first_layout + space.layouts - 1,
        space.targets,
        space.level_names(", ")
    );
    let _ = writeln!(r, "| rank | candidate | score ({}) | within tolerance |", space.methods[0]);
    let _ = writeln!(r, "|---|---|---|---|");
    for (i, (c, cells, sc)) in s.ranked.iter().enumerate().take(10) {
        let res = residuals(space.size, cells, &space.methods[0]);
        let ok = res.iter().filter(|x| x.ok()).count();
        let _ = writeln!(r, "| {} | {} | {sc:.2} | {ok}/{} |", i + 1, c.key, res.len());
    }
    let _ = writeln!(r);
    for (key, why) in &s.infeasible {
        let _ = writeln!(r, "- `{key}`: {why}");
    }
    if !s.infeasible.is_empty() {
        let _ = writeln!(r);
    }
    if let Some((best, cells, _)) = s.ranked.first().filter(|b| b.2.is_finite()) {
        let _ = writeln!(r, "Best: `{}`\n", best.key);
        let _ = writeln!(r, "| method | level | metric | paper | ours | residual | tolerance | within |");
        let _ = writeln!(r, "|---|---|---|---|---|---|---|---|");
        for m in &space.methods {
            for x in residuals(space.size, cells, m) {
                let _ = writeln!(
                    r,
                    "| {m} | {} | {} | {:.2} | {:.2} | {:+.1} % | ±{:.0} % | {} |",
                    x.level,
                    x.metric,
                    x.paper,
                    x.ours,
                    100.0 * x.rel(),
                    100.0 * x.tol,
                    if x.ok() { "yes" } else { "**no**" }
                );
            }
        }
        let _ = writeln!(r, "\nSuccess of the best candidate (for orientation; not fitted):\n");
        let _ = writeln!(r, "| method | none | low | moderate | high |");
        let _ = writeln!(r, "|---|---|---|---|---|");
        for m in &space.methods {
            let cell = |l: Level| {
                cells.iter().find(|c| &c.method == m && c.level == l).map_or("–".to_string(), |c| {
                    format!("{:.1} %", 100.0 * c.successes as f64 / c.episodes.max(1) as f64)
                })
            };
            let row = Level::ALL.map(cell).join(" | ");
            let _ = writeln!(r, "| {m} | {row} |");
        }
        let _ = writeln!(r);
    }
    r
}
