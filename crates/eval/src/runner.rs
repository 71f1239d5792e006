//! The suite runner: methods x instances, in parallel, written as they complete so an
//! interrupted run resumes where it stopped.
//!
//! Every instance (suite cell, layout seed, target, simulator seed) is identical for every
//! method. Rows are appended to the per-episode CSV one complete line per write and
//! flushed; on resume, the file is read back, a torn last line (from a kill mid-write) is
//! dropped, and only the missing (method, instance) pairs run.

use crate::metrics;
use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use trinav_core::Planner;
use trinav_sim::{
    run_episode, Contact, DynamicsKind, Level, ObstacleKind, Scenario, Sim, SimOptions, SuiteSize,
};

/// One test instance: a suite cell, a layout and a target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Instance {
    /// World size (5 or 20 m).
    pub size: u32,
    /// Congestion level name (`none`, `low`, `moderate`, `high`).
    pub level: Level,
    /// Layout seed of the suite generator.
    pub layout_seed: u64,
    /// Target index in the scenario.
    pub target: usize,
}

/// Table order of a level (none, low, moderate, high).
pub fn level_rank(l: Level) -> usize {
    Level::ALL.iter().position(|x| *x == l).unwrap_or(0)
}

impl Instance {
    /// The suite scenario of this instance.
    pub fn scenario(&self) -> Result<Scenario> {
        let size = match self.size {
            5 => SuiteSize::S5,
            20 => SuiteSize::S20,
            s => anyhow::bail!("unknown suite size {s}; expected 5 or 20"),
        };
        Ok(trinav_sim::paper_cell(size, self.level, self.layout_seed))
    }

    /// Simulator seed of this instance (sensor noise, etc.): the same for every method.
    pub fn sim_seed(&self) -> u64 {
        // SplitMix-style mixing of the instance coordinates.
        let mut z = self.layout_seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (self.target as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9)
            ^ (self.size as u64) << 48
            ^ (level_rank(self.level) as u64) << 56;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// The instances of a set of cells: `layouts` layout seeds (from `first_layout`) times
/// `targets` targets each.
pub fn instances(
    sizes: &[u32],
    levels: &[Level],
    first_layout: u64,
    layouts: u64,
    targets: usize,
) -> Vec<Instance> {
    let mut v = Vec::new();
    for &size in sizes {
        for &level in levels {
            for layout_seed in first_layout..first_layout + layouts {
                for target in 0..targets {
                    v.push(Instance { size, level, layout_seed, target });
                }
            }
        }
    }
    v
}

/// One evaluated episode: a row of the per-episode CSV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// Method (planner) name.
    pub method: String,
    /// World size (m).
    pub size: u32,
    /// Congestion level.
    pub level: Level,
    /// Layout seed.
    pub layout_seed: u64,
    /// Target index.
    pub target: usize,
    /// `success`, `collision`, `exit` or `timeout`.
    pub outcome: String,
    /// Control steps taken.
    pub steps: usize,
    /// Path length (m).
    pub path_length: f64,
    /// Mean distance to the nearest obstacle centre (m), the paper's convention; empty without obstacles.
    pub clearance: Option<f64>,
    /// Mean distance to the nearest obstacle surface (m); empty without obstacles.
    pub clearance_surface: Option<f64>,
    /// Smoothness (rad, sum of heading changes between motion vectors).
    pub smoothness: f64,
    /// Mean planning time per step (ms).
    pub plan_time_ms: f64,
    /// Electrical energy (J).
    pub energy_j: f64,
    /// What a collision was with (collisions only).
    pub contact: Option<Contact>,
}

impl EpisodeRow {
    fn key(&self) -> (String, Instance) {
        (
            self.method.clone(),
            Instance {
                size: self.size,
                level: self.level,
                layout_seed: self.layout_seed,
                target: self.target,
            },
        )
    }
}

/// Builds a fresh planner for a method and an episode's scenario.
pub trait PlannerFactory: Sync {
    /// A planner for `method` on `scenario`.
    fn make(&self, method: &str, scenario: &Scenario) -> Result<Box<dyn Planner>>;
}

/// What to run.
#[derive(Debug, Clone)]
pub struct EvalSpec {
    /// Method names, resolved by the factory.
    pub methods: Vec<String>,
    /// Instances, identical for every method.
    pub instances: Vec<Instance>,
    /// Vehicle model.
    pub dynamics: DynamicsKind,
    /// Sensor noise on (the scenario's noise model) or off.
    pub sensor_noise: bool,
}

/// Runs one episode and reduces it to a row.
pub fn run_one(
    method: &str,
    inst: &Instance,
    spec: &EvalSpec,
    factory: &dyn PlannerFactory,
) -> Result<EpisodeRow> {
    let scenario = inst.scenario()?;
    let mut planner = factory.make(method, &scenario)?;
    let opts = SimOptions { dynamics: spec.dynamics, sensor_noise: spec.sensor_noise, seed: inst.sim_seed() };
    let mut sim = Sim::new(&scenario, inst.target, &opts).with_context(|| format!("instance {inst:?}"))?;
    let ep = run_episode(&mut sim, planner.as_mut())?;
    let xy = ep.positions();
    let centre: Vec<Option<f64>> = ep.records.iter().map(|r| r.clearance_centre).collect();
    let surface: Vec<Option<f64>> = ep.records.iter().map(|r| r.clearance_surface).collect();
    let plan_ms = if ep.records.is_empty() {
        0.0
    } else {
        1e3 * ep.records.iter().map(|r| r.plan_time_s).sum::<f64>() / ep.records.len() as f64
    };
    Ok(EpisodeRow {
        method: method.to_string(),
        size: inst.size,
        level: inst.level,
        layout_seed: inst.layout_seed,
        target: inst.target,
        outcome: ep.termination.as_str().to_string(),
        steps: ep.steps,
        path_length: metrics::path_length(&xy),
        clearance: metrics::mean_clearance(&centre),
        clearance_surface: metrics::mean_clearance(&surface),
        smoothness: metrics::smoothness(&xy),
        plan_time_ms: plan_ms,
        energy_j: ep.energy_j,
        contact: ep.contact,
    })
}

/// Reads the rows already in `path`, dropping a torn last line; rewrites the file
/// atomically if one was dropped.
pub fn read_rows(path: &Path) -> Result<Vec<EpisodeRow>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    if let Some(first) = text.lines().next() {
        anyhow::ensure!(
            first == EpisodeRow::header().trim_end(),
            "{}: the header is not this version's (`{}`); it was written by another trinav version. \
             Move it away or choose another --out to start afresh",
            path.display(),
            EpisodeRow::header().trim_end()
        );
    }
    let mut rows = Vec::new();
    let mut torn = false;
    let mut rdr = csv_lite::Reader::new(&text);
    while let Some(rec) = rdr.next_record() {
        match rec.and_then(|r| EpisodeRow::from_record(&r)) {
            Ok(row) => rows.push(row),
            Err(_) if rdr.at_end() => torn = true,
            Err(e) => anyhow::bail!("{}: malformed row: {e}", path.display()),
        }
    }
    if torn || (!text.is_empty() && !text.ends_with('\n')) {
        let mut s = EpisodeRow::header().to_string();
        for r in &rows {
            s.push_str(&r.to_line());
        }
        crate::io::write_atomic(path, s.as_bytes())?;
    }
    Ok(rows)
}

/// Runs every missing (method, instance) pair of `spec` in parallel, appending to
/// `episodes_csv`; returns all rows (old and new), sorted by method then instance.
pub fn run_eval(
    spec: &EvalSpec,
    factory: &dyn PlannerFactory,
    episodes_csv: &Path,
    on_done: &(dyn Fn() + Sync),
) -> Result<Vec<EpisodeRow>> {
    let mut rows = read_rows(episodes_csv)?;
    let done: HashSet<(String, Instance)> = rows.iter().map(|r| r.key()).collect();
    let todo: Vec<(String, Instance)> = spec
        .methods
        .iter()
        .flat_map(|m| spec.instances.iter().map(move |i| (m.clone(), *i)))
        .filter(|k| !done.contains(k))
        .collect();
    if let Some(dir) = episodes_csv.parent() {
        std::fs::create_dir_all(dir).ok();
    }
    let new_file = !episodes_csv.exists();
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(episodes_csv)
        .with_context(|| format!("opening {}", episodes_csv.display()))?;
    let writer = Mutex::new(file);
    if new_file {
        writer.lock().unwrap().write_all(EpisodeRow::header().as_bytes())?;
    }
    let fresh: Vec<EpisodeRow> = todo
        .par_iter()
        .map(|(m, inst)| {
            let row = run_one(m, inst, spec, factory)?;
            {
                let mut f = writer.lock().map_err(|_| anyhow::anyhow!("writer poisoned"))?;
                f.write_all(row.to_line().as_bytes())?;
                f.flush()?;
            }
            on_done();
            Ok(row)
        })
        .collect::<Result<Vec<_>>>()?;
    writer.into_inner().map_err(|_| anyhow::anyhow!("writer poisoned"))?.sync_all()?;
    rows.extend(fresh);
    // Return only this spec's episodes (the file may hold others from earlier runs).
    let wanted: HashSet<(String, Instance)> =
        spec.methods.iter().flat_map(|m| spec.instances.iter().map(move |i| (m.clone(), *i))).collect();
    rows.retain(|r| wanted.contains(&r.key()));
    rows.sort_by(|a, b| {
        (a.method.as_str(), a.size, level_rank(a.level), a.layout_seed, a.target).cmp(&(
            b.method.as_str(),
            b.size,
            level_rank(b.level),
            b.layout_seed,
            b.target,
        ))
    });
    Ok(rows)
}

/// Minimal CSV support for our own numeric rows (no quoting needed: no field holds a comma).
mod csv_lite {
    pub struct Reader<'a> {
        lines: std::iter::Peekable<std::str::Lines<'a>>,
        header_skipped: bool,
    }
    impl<'a> Reader<'a> {
        pub fn new(text: &'a str) -> Self {
            Self { lines: text.lines().peekable(), header_skipped: false }
        }
        pub fn next_record(&mut self) -> Option<anyhow::Result<Vec<String>>> {
            if !self.header_skipped {
                self.header_skipped = true;
                self.lines.next()?;
            }
            let line = self.lines.next()?;
            Some(Ok(line.split(',').map(|s| s.to_string()).collect()))
        }
        pub fn at_end(&mut self) -> bool {
            self.lines.peek().is_none()
        }
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

impl EpisodeRow {
    /// The CSV header line.
    pub fn header() -> &'static str {
        "method,size,level,layout_seed,target,outcome,steps,path_length,clearance,clearance_surface,smoothness,plan_time_ms,energy_j,collider,collider_kind,collider_bearing_rad,collider_warning_steps\n"
    }

    /// One CSV line (with the trailing newline).
    pub fn to_line(&self) -> String {
        // Collider columns: index, kind, bearing (rad, body frame), steps between a beam's
        // first return from it and the contact (`never` if none did); all empty without a
        // collision.
        let contact = match &self.contact {
            None => ",,,".to_string(),
            Some(c) => format!(
                "{},{},{},{}",
                c.obstacle,
                c.kind.as_str(),
                c.bearing,
                c.warning_steps.map_or("never".to_string(), |s| s.to_string())
            ),
        };
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{contact}\n",
            self.method,
            self.size,
            self.level,
            self.layout_seed,
            self.target,
            self.outcome,
            self.steps,
            self.path_length,
            opt(self.clearance),
            opt(self.clearance_surface),
            self.smoothness,
            self.plan_time_ms,
            self.energy_j
        )
    }

    fn from_record(f: &[String]) -> Result<Self> {
        anyhow::ensure!(f.len() == 17, "expected 17 fields, found {}", f.len());
        let num = |i: usize| -> Result<f64> {
            f[i].parse::<f64>().with_context(|| format!("field {i}: `{}`", f[i]))
        };
        let optn = |i: usize| -> Result<Option<f64>> {
            if f[i].is_empty() {
                Ok(None)
            } else {
                num(i).map(Some)
            }
        };
        Ok(EpisodeRow {
            method: f[0].clone(),
            size: f[1].parse()?,
            level: f[2].parse::<Level>().map_err(anyhow::Error::msg)?,
            layout_seed: f[3].parse()?,
            target: f[4].parse()?,
            outcome: f[5].clone(),
            steps: f[6].parse()?,
            path_length: num(7)?,
            clearance: optn(8)?,
            clearance_surface: optn(9)?,
            smoothness: num(10)?,
            plan_time_ms: num(11)?,
            energy_j: num(12)?,
            contact: if f[13].is_empty() {
                None
            } else {
                Some(Contact {
                    obstacle: f[13].parse().with_context(|| format!("field 13: `{}`", f[13]))?,
                    kind: f[14].parse::<ObstacleKind>().map_err(|e| anyhow::anyhow!("field 14: {e}"))?,
                    bearing: num(15)?,
                    warning_steps: match f[16].as_str() {
                        "never" => None,
                        v => Some(v.parse().with_context(|| format!("field 16: `{v}`"))?),
                    },
                })
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(contact: Option<Contact>) -> EpisodeRow {
        EpisodeRow {
            method: "mpc".into(),
            size: 5,
            level: Level::High,
            layout_seed: 3,
            target: 1,
            outcome: if contact.is_some() { "collision" } else { "success" }.into(),
            steps: 41,
            path_length: 2.0500000000000003,
            clearance: Some(0.1 + 0.2),
            clearance_surface: None,
            smoothness: 1.0 / 3.0,
            plan_time_ms: 0.204,
            energy_j: 33.25,
            contact,
        }
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("trinav-runner-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d.join("episodes.csv")
    }

    #[test]
    fn rows_round_trip_exactly_with_and_without_a_contact() {
        let rows = vec![
            row(None),
            row(Some(Contact {
                obstacle: 7,
                kind: ObstacleKind::Moving,
                bearing: -1.2345678901234567,
                warning_steps: None,
            })),
            row(Some(Contact {
                obstacle: 0,
                kind: ObstacleKind::Wall,
                bearing: 0.5,
                warning_steps: Some(12),
            })),
        ];
        let path = tmp("roundtrip");
        let mut text = EpisodeRow::header().to_string();
        for r in &rows {
            text.push_str(&r.to_line());
        }
        std::fs::write(&path, &text).unwrap();
        let back = read_rows(&path).unwrap();
        assert_eq!(back.len(), 3);
        for (a, b) in rows.iter().zip(&back) {
            assert_eq!(a.to_line(), b.to_line());
            assert_eq!(a.contact, b.contact);
            assert_eq!(a.clearance, b.clearance);
        }
        assert!(text.contains(",7,moving,-1.2345678901234567,never\n"), "{text}");
    }

    #[test]
    fn a_torn_last_line_is_dropped_and_the_file_repaired() {
        let path = tmp("torn");
        let full = row(None).to_line();
        std::fs::write(&path, format!("{}{full}{}", EpisodeRow::header(), &full[..20])).unwrap();
        assert_eq!(read_rows(&path).unwrap().len(), 1);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), format!("{}{full}", EpisodeRow::header()));
    }

    #[test]
    fn a_file_from_another_version_is_refused_clearly() {
        let path = tmp("old");
        std::fs::write(&path, "method,size,level,layout_seed,target,outcome\nmpc,5,high,0,0,success\n")
            .unwrap();
        let e = read_rows(&path).unwrap_err().to_string();
        assert!(e.contains("header") && e.contains("another --out"), "{e}");
        let path = tmp("badkind");
        let line =
            row(None).to_line().replace(",,,,\n", ",3,rock,0.1,never\n").replace("success", "collision");
        std::fs::write(&path, format!("{}{line}{line}", EpisodeRow::header())).unwrap();
        let e = read_rows(&path).unwrap_err().to_string();
        assert!(e.contains("rock"), "{e}");
    }
}
