//! The suite runner: methods x instances, in parallel, written as they complete so an
//! interrupted run resumes where it stopped.
//!
//! Every instance (suite cell, layout seed, target, simulator seed) is identical for every
//! method. Rows are appended to the per-episode CSV one complete line per write and
//! flushed; on resume, the file is read back, a torn last line (from a kill mid-write) is
//! dropped, and only the missing (method, instance) pairs run.

pub use crate::episode_row::{read_rows, EpisodeRow};
use crate::metrics;
use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use trinav_core::Planner;
use trinav_sim::{run_episode, DynamicsKind, Level, Scenario, Sim, SimOptions, Suite, SuiteSize};

/// Where an instance's world comes from.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum World {
    /// A suite cell and a layout seed of its generator.
    Suite {
        /// Which suite's rules (`paper`, `paper-v1`, `dense` or a family).
        suite: Suite,
        /// World size.
        size: SuiteSize,
        /// Congestion level.
        level: Level,
        /// Layout seed of the suite generator.
        layout_seed: u64,
    },
    /// A scenario file (its path as given), flown for the `repeat`-th time: repeats
    /// differ only in the simulator seed (sensor noise, dropouts, pose noise).
    File {
        /// The file's path as given on the command line; the key into [`Files`].
        scenario: String,
        /// Repeat index, from 0.
        repeat: u32,
    },
}

/// Scenario files of an evaluation, parsed and validated, by their path as given.
pub type Files = std::collections::BTreeMap<String, Scenario>;

/// One test instance: a world (suite cell and layout, or a scenario file and repeat) and a
/// target.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Instance {
    /// The world.
    pub world: World,
    /// Target index in the scenario.
    pub target: usize,
}

/// Table order of a level (none, low, moderate, high).
pub fn level_rank(l: Level) -> usize {
    Level::ALL.iter().position(|x| *x == l).unwrap_or(0)
}

/// 64-bit finalizer (SplitMix64's), used to mix instance coordinates into a seed.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Instance {
    /// An instance of a suite.
    pub fn suite(suite: Suite, size: SuiteSize, level: Level, layout_seed: u64, target: usize) -> Self {
        Self { world: World::Suite { suite, size, level, layout_seed }, target }
    }

    /// The suite coordinates (size, level, layout seed), or `None` for a scenario file.
    pub fn suite_cell(&self) -> Option<(SuiteSize, Level, u64)> {
        match self.world {
            World::Suite { size, level, layout_seed, .. } => Some((size, level, layout_seed)),
            World::File { .. } => None,
        }
    }

    /// The scenario of this instance: generated for a suite cell, looked up in `files`
    /// for a scenario file.
    pub fn scenario(&self, files: &Files) -> Result<Scenario> {
        match &self.world {
            World::Suite { suite, size, level, layout_seed } => Ok(suite.cell(*size, *level, *layout_seed)),
            World::File { scenario, .. } => files
                .get(scenario)
                .cloned()
                .with_context(|| format!("scenario file {scenario} is not loaded in this evaluation")),
        }
    }

    /// Simulator seed of this instance (sensor noise, etc.): the same for every method.
    /// For a scenario file it follows from the file's base name (so `./a.toml` and `a.toml`
    /// agree), the target and the repeat.
    pub fn sim_seed(&self) -> u64 {
        match &self.world {
            // The dense suite's code is 0, so its seeds are the ones it always had.
            World::Suite { suite, size, level, layout_seed } => mix64(
                layout_seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    ^ (self.target as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9)
                    ^ (suite_code(*suite) << 40)
                    ^ u64::from(size.metres()) << 48
                    ^ (level_rank(*level) as u64) << 56,
            ),
            World::File { scenario, repeat } => {
                let base = Path::new(scenario).file_name().and_then(|n| n.to_str()).unwrap_or(scenario);
                // FNV-1a of the base name: stable across platforms and Rust versions.
                let name = base.bytes().fold(0xCBF2_9CE4_8422_2325u64, |h, b| {
                    (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3)
                });
                mix64(
                    name ^ (self.target as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9)
                        ^ u64::from(*repeat).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                )
            }
        }
    }

    /// What flying this instance costs, in comparable units for progress estimates: the
    /// expected distance to the target (m). Suite targets lie on a ring around the field,
    /// so half the side stands for it; a file's is the straight line from start to target.
    pub fn expected_work(&self, files: &Files) -> f64 {
        match &self.world {
            World::Suite { size, .. } => size.side_m() / 2.0,
            World::File { scenario, .. } => files
                .get(scenario)
                .and_then(|sc| {
                    sc.targets.get(self.target).map(|t| (t.x - sc.start.x).hypot(t.y - sc.start.y))
                })
                .unwrap_or(1.0)
                .max(0.5),
        }
    }

    /// Sort key: suite instances first (suite, size, level, layout, target), then files.
    fn order_key(&self) -> (u8, u32, usize, u64, &str, u32, usize) {
        match &self.world {
            World::Suite { suite, size, level, layout_seed } => {
                (suite_rank(*suite), size.metres(), level_rank(*level), *layout_seed, "", 0, self.target)
            }
            World::File { scenario, repeat } => (u8::MAX, 0, 0, 0, scenario.as_str(), *repeat, self.target),
        }
    }
}

/// Where a suite's rows sort: by [`suite_code`], `paper-v1` after `paper`.
fn suite_rank(s: Suite) -> u8 {
    2 * suite_code(s) as u8 + u8::from(s == Suite::PaperV1)
}

/// Stable code of a suite in seeds (never reuse one: it decides seeds). `paper-v1` shares
/// `paper`'s: its episodes draw the noise they drew when it was `paper`, and a paper and a
/// paper-v1 row of the same instance are paired.
fn suite_code(s: Suite) -> u64 {
    match s {
        Suite::Dense => 0,
        Suite::Paper | Suite::PaperV1 => 1,
        Suite::Forest => 2,
        Suite::Walls => 3,
        Suite::Arena => 4,
        Suite::Traffic => 5,
        Suite::Mixed => 6,
    }
}

/// The instances of a set of cells of `suite`: `layouts` layout seeds (from
/// `first_layout`) times `targets` targets each.
pub fn instances(
    suite: Suite,
    sizes: &[SuiteSize],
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
                    v.push(Instance::suite(suite, size, level, layout_seed, target));
                }
            }
        }
    }
    v
}

/// The instances of scenario files: every file x its first `targets` targets (all of them
/// when `None`) x `repeats` repeats. Fails, naming the file, when a file has fewer targets.
pub fn file_instances(files: &Files, targets: Option<usize>, repeats: u32) -> Result<Vec<Instance>> {
    let mut v = Vec::new();
    for (name, sc) in files {
        let n = sc.targets.len();
        let k = targets.unwrap_or(n);
        anyhow::ensure!(
            (1..=n).contains(&k),
            "--targets: {k} is out of range for {name}, which has {n} target(s) (allowed: 1..={n})"
        );
        for repeat in 0..repeats {
            for target in 0..k {
                v.push(Instance { world: World::File { scenario: name.clone(), repeat }, target });
            }
        }
    }
    Ok(v)
}

/// What decides a method's behaviour beyond the binary: role -> digest or setting.
pub type Sources = std::collections::BTreeMap<String, String>;

/// Builds a fresh planner for a method and an episode's scenario.
pub trait PlannerFactory: Sync {
    /// A planner for `method` on `scenario`.
    fn make(&self, method: &str, scenario: &Scenario) -> Result<Box<dyn Planner>>;

    /// What decides `method`'s behaviour beyond the binary itself (digests of the files it
    /// reads, settings it was given), for result manifests. Fails on an unknown method or
    /// a file that cannot be read.
    fn sources(&self, method: &str) -> Result<Sources>;
}

/// Progress of a run of episodes, in work units that are comparable across episodes
/// ([`Instance::expected_work`]), so an estimate of the time left holds whatever order the
/// episodes finish in.
pub trait EpisodeProgress: Sync {
    /// The run starts: `episodes` are left to fly (resumed ones are not counted), with
    /// `work` expected work in all.
    fn begin(&self, episodes: usize, work: f64);
    /// One episode finished; `work` is its expected work.
    fn done(&self, work: f64);
}

/// A closure is told of each finished episode (and nothing else).
impl<F: Fn() + Sync> EpisodeProgress for F {
    fn begin(&self, _: usize, _: f64) {}
    fn done(&self, _: f64) {
        self()
    }
}

/// What to run.
#[derive(Debug, Clone)]
pub struct EvalSpec {
    /// Method names, resolved by the factory.
    pub methods: Vec<String>,
    /// Instances, identical for every method.
    pub instances: Vec<Instance>,
    /// The scenario files the instances refer to (empty for the suite alone).
    pub files: Files,
    /// Vehicle model.
    pub dynamics: DynamicsKind,
    /// Sensor noise on (the scenario's noise model) or off.
    pub sensor_noise: bool,
    /// Command latency (s) for every world, replacing the scenario's
    /// `vehicle.command_latency_s`; `None` keeps each scenario's own (0 for suite cells).
    pub command_latency_s: Option<f64>,
}

/// Runs one episode and reduces it to a row.
pub fn run_one(
    method: &str,
    inst: &Instance,
    spec: &EvalSpec,
    factory: &dyn PlannerFactory,
) -> Result<EpisodeRow> {
    let mut scenario = inst.scenario(&spec.files)?;
    if let Some(l) = spec.command_latency_s {
        scenario.vehicle.command_latency_s = l;
    }
    fly(method, inst, &scenario, spec.dynamics, spec.sensor_noise, factory)
}

/// Flies `method` once on `scenario` (the world of `inst`, which gives the target, the
/// simulator seed and the row's labels) and reduces the episode to a row.
pub fn fly(
    method: &str,
    inst: &Instance,
    scenario: &Scenario,
    dynamics: DynamicsKind,
    sensor_noise: bool,
    factory: &dyn PlannerFactory,
) -> Result<EpisodeRow> {
    let mut planner = factory.make(method, scenario)?;
    let opts = SimOptions { dynamics, sensor_noise, seed: inst.sim_seed() };
    let mut sim = Sim::new(scenario, inst.target, &opts).with_context(|| format!("instance {inst:?}"))?;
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
        instance: inst.clone(),
        outcome: ep.termination,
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

/// Runs every missing (method, instance) pair of `spec` in parallel, appending to
/// `episodes_csv`; returns all rows (old and new), sorted by method then instance.
pub fn run_eval(
    spec: &EvalSpec,
    factory: &dyn PlannerFactory,
    episodes_csv: &Path,
    progress: &dyn EpisodeProgress,
) -> Result<Vec<EpisodeRow>> {
    let mut rows = read_rows(episodes_csv)?;
    let done: HashSet<(String, Instance)> = rows.iter().map(|r| r.key()).collect();
    let todo: Vec<(String, Instance)> = spec
        .methods
        .iter()
        .flat_map(|m| spec.instances.iter().map(move |i| (m.clone(), i.clone())))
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
    progress.begin(todo.len(), todo.iter().map(|(_, inst)| inst.expected_work(&spec.files)).sum());
    let fresh: Vec<EpisodeRow> = todo
        .par_iter()
        .map(|(m, inst)| {
            let row = run_one(m, inst, spec, factory)?;
            {
                let mut f = writer.lock().map_err(|_| anyhow::anyhow!("writer poisoned"))?;
                f.write_all(row.to_line().as_bytes())?;
                f.flush()?;
            }
            progress.done(inst.expected_work(&spec.files));
            Ok(row)
        })
        .collect::<Result<Vec<_>>>()?;
    writer.into_inner().map_err(|_| anyhow::anyhow!("writer poisoned"))?.sync_all()?;
    rows.extend(fresh);
    // Return only this spec's episodes (the file may hold others from earlier runs).
    let wanted: HashSet<(String, Instance)> = spec
        .methods
        .iter()
        .flat_map(|m| spec.instances.iter().map(move |i| (m.clone(), i.clone())))
        .collect();
    rows.retain(|r| wanted.contains(&r.key()));
    rows.sort_by(|a, b| {
        (a.method.as_str(), a.instance.order_key()).cmp(&(b.method.as_str(), b.instance.order_key()))
    });
    Ok(rows)
}
