//! `evaluate`: methods x instances through trinav-eval's runner, rows as dicts with the
//! columns of `trinav eval`'s episodes.csv (ready for `pandas.DataFrame`).

use crate::config::{check_suite, level};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use std::path::PathBuf;
use trinav_eval::registry::{default_policies_dir, Registry};
use trinav_eval::runner::{self, EpisodeRow, EvalSpec, Files, World};
use trinav_sim::{Scenario, Termination};

/// Suite targets per layout used by `trinav eval` (4 of the 8 the generator places).
const SUITE_TARGETS: usize = 4;

/// Every target (or the first `targets`) of every scenario file, `repeats` times, and the
/// files, parsed.
fn file_instances(
    paths: Vec<PathBuf>,
    targets: Option<usize>,
    repeats: u32,
) -> PyResult<(Vec<runner::Instance>, Files)> {
    if repeats == 0 {
        return Err(PyValueError::new_err("repeats must be >= 1"));
    }
    let mut files = Files::new();
    for p in paths {
        let sc = Scenario::load(&p).map_err(|e| crate::chain_err(anyhow::Error::from(e)))?;
        files.insert(p.display().to_string(), sc);
    }
    if files.is_empty() {
        return Err(PyValueError::new_err("scenarios: give at least one file"));
    }
    Ok((runner::file_instances(&files, targets, repeats).map_err(crate::chain_err)?, files))
}

/// One episode row as the dict `evaluate` returns.
fn row_dict<'py>(py: Python<'py>, r: &EpisodeRow) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("method", &r.method)?;
    let none = py.None();
    match &r.instance.world {
        World::Suite { suite, size, level, layout_seed } => {
            d.set_item("suite", suite.as_str())?;
            d.set_item("size", size.metres())?;
            d.set_item("level", level.to_string())?;
            d.set_item("layout_seed", layout_seed)?;
        }
        World::File { .. } => {
            for k in ["suite", "size", "level", "layout_seed"] {
                d.set_item(k, &none)?;
            }
        }
    }
    d.set_item("target", r.instance.target)?;
    d.set_item("outcome", r.outcome.as_str())?;
    d.set_item("success", r.outcome == Termination::Success)?;
    d.set_item("steps", r.steps)?;
    d.set_item("path_length", r.path_length)?;
    d.set_item("clearance", r.clearance)?;
    d.set_item("clearance_surface", r.clearance_surface)?;
    d.set_item("smoothness", r.smoothness)?;
    d.set_item("plan_time_ms", r.plan_time_ms)?;
    d.set_item("energy_j", r.energy_j)?;
    match &r.contact {
        Some(c) => {
            d.set_item("collider", c.obstacle)?;
            d.set_item("collider_kind", c.kind.as_str())?;
            d.set_item("collider_bearing_rad", c.bearing)?;
            d.set_item("collider_warning_steps", c.warning_steps)?;
        }
        None => {
            for k in ["collider", "collider_kind", "collider_bearing_rad", "collider_warning_steps"] {
                d.set_item(k, &none)?;
            }
        }
    }
    match &r.instance.world {
        World::File { scenario, repeat } => {
            d.set_item("scenario", scenario)?;
            d.set_item("repeat", repeat)?;
        }
        World::Suite { .. } => {
            d.set_item("scenario", &none)?;
            d.set_item("repeat", &none)?;
        }
    }
    Ok(d)
}

/// Evaluates `methods` on suite cells (`sizes` x `levels`, `layouts` layout seeds from
/// `first_layout`, `targets` targets each) or, with `scenarios`, on scenario files
/// (`repeats` noise seeds each). Every instance is identical for every method, and the
/// rows equal `trinav eval`'s for the same arguments. With `out`, rows are also appended
/// to `out/episodes.csv` and an interrupted call resumes from it. Returns a list of dicts.
#[pyfunction]
#[pyo3(signature = (methods, sizes = vec![5, 20], levels = vec!["high".to_string()], layouts = 10, first_layout = 0, targets = None, suite = "paper", scenarios = None, repeats = 1, dynamics = "kinematic", noise = true, out = None, policies_dir = None))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    methods: Vec<String>,
    sizes: Vec<u32>,
    levels: Vec<String>,
    layouts: u64,
    first_layout: u64,
    targets: Option<usize>,
    suite: &str,
    scenarios: Option<Vec<PathBuf>>,
    repeats: u32,
    dynamics: &str,
    noise: bool,
    out: Option<PathBuf>,
    policies_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyList>> {
    let suite = check_suite(suite)?;
    if methods.is_empty() {
        return Err(PyValueError::new_err("methods: give at least one method"));
    }
    let dynamics = crate::scenario::dynamics(dynamics)?;
    let registry = Registry::new(policies_dir.unwrap_or_else(default_policies_dir));
    // Build each method once on a world of the evaluation, so a bad name or a missing
    // policy fails here with its reason instead of inside the parallel run.
    let (instances, files) = match scenarios {
        Some(paths) => file_instances(paths, targets, repeats)?,
        None => {
            let levels = levels.iter().map(|l| level(l)).collect::<PyResult<Vec<_>>>()?;
            let sizes = sizes.iter().map(|s| crate::config::suite_size(*s)).collect::<PyResult<Vec<_>>>()?;
            let k = targets.unwrap_or(SUITE_TARGETS);
            if !(1..=8).contains(&k) {
                return Err(PyValueError::new_err(format!(
                    "targets must be in [1, 8] for the suite, got {k}"
                )));
            }
            if layouts == 0 || sizes.is_empty() || levels.is_empty() {
                return Err(PyValueError::new_err("sizes, levels and layouts must not be empty or 0"));
            }
            (runner::instances(suite, &sizes, &levels, first_layout, layouts, k), Files::new())
        }
    };
    let spec = EvalSpec { methods, instances, files, dynamics, sensor_noise: noise, command_latency_s: None };
    let probe = spec.instances[0].scenario(&spec.files).map_err(crate::chain_err)?;
    for m in &spec.methods {
        crate::guard("evaluate", || {
            use trinav_eval::runner::PlannerFactory;
            registry.make(m, &probe).map(|_| ()).map_err(crate::chain_err)
        })?;
    }
    let rows = py.detach(|| {
        crate::guard("evaluate", || match &out {
            Some(dir) => {
                let _lock = trinav_core::io::lock_dir(dir).map_err(|e| crate::chain_err(e.into()))?;
                runner::run_eval(&spec, &registry, &dir.join("episodes.csv"), &|| {})
                    .map_err(crate::chain_err)
            }
            None => spec
                .methods
                .par_iter()
                .flat_map_iter(|m| spec.instances.iter().map(move |i| (m, i)))
                .map(|(m, i)| runner::run_one(m, i, &spec, &registry))
                .collect::<anyhow::Result<Vec<_>>>()
                .map_err(crate::chain_err),
        })
    })?;
    let list = PyList::empty(py);
    for r in &rows {
        list.append(row_dict(py, r)?)?;
    }
    Ok(list)
}
