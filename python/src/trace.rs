//! Traces (docs/trace-format.md) and episode records as NumPy arrays, one row per step.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use trinav_sim::StepRecord;

fn column<'py>(
    py: Python<'py>,
    recs: &[StepRecord],
    f: impl Fn(&StepRecord) -> f64,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, recs.iter().map(f).collect())
}

/// Per-step arrays of `recs`: `step` (int64), `t`, `x`, `y`, `z`, `yaw`, `u`, `r_cmd`,
/// `r`, `energy_j`, `plan_time_s`, `clearance_centre`, `clearance_surface` (NaN without
/// obstacles), `ranges` (steps x beams, NaN = no return) and `dynamic` (steps x moving
/// obstacles x (x, y, radius)).
pub fn records_to_dict<'py>(py: Python<'py>, recs: &[StepRecord]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("step", PyArray1::from_vec(py, recs.iter().map(|r| r.step as i64).collect()))?;
    d.set_item("t", column(py, recs, |r| r.t))?;
    d.set_item("x", column(py, recs, |r| r.x))?;
    d.set_item("y", column(py, recs, |r| r.y))?;
    d.set_item("z", column(py, recs, |r| r.z))?;
    d.set_item("yaw", column(py, recs, |r| r.yaw))?;
    d.set_item("u", column(py, recs, |r| r.u))?;
    d.set_item("r_cmd", column(py, recs, |r| r.r_cmd))?;
    d.set_item("r", column(py, recs, |r| r.r))?;
    d.set_item("energy_j", column(py, recs, |r| r.energy_j))?;
    d.set_item("plan_time_s", column(py, recs, |r| r.plan_time_s))?;
    d.set_item("clearance_centre", column(py, recs, |r| r.clearance_centre.unwrap_or(f64::NAN)))?;
    d.set_item("clearance_surface", column(py, recs, |r| r.clearance_surface.unwrap_or(f64::NAN)))?;
    let beams = recs.first().map_or(0, |r| r.ranges.len());
    let ranges: Vec<f64> = recs
        .iter()
        .flat_map(|r| (0..beams).map(|k| r.ranges.get(k).copied().flatten().unwrap_or(f64::NAN)))
        .collect();
    d.set_item("ranges", PyArray1::from_vec(py, ranges).reshape([recs.len(), beams])?)?;
    let movers = recs.first().map_or(0, |r| r.dynamic.len());
    let dynamic: Vec<f64> = recs
        .iter()
        .flat_map(|r| {
            (0..movers).flat_map(move |k| r.dynamic.get(k).map_or([f64::NAN; 3], |o| [o.x, o.y, o.radius]))
        })
        .collect();
    d.set_item("dynamic", PyArray1::from_vec(py, dynamic).reshape([recs.len(), movers, 3])?)?;
    Ok(d)
}

/// Reads a trace file: the per-step arrays of [`records_to_dict`], plus `header` and
/// `outcome` (None when the file was cut short) as dicts.
#[pyfunction]
pub fn read_trace(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let tr = trinav_sim::read_trace(&path).map_err(|e| crate::chain_err(anyhow::Error::from(e)))?;
    let d = records_to_dict(py, &tr.steps)?;
    d.set_item(
        "header",
        crate::json::to_py(py, &serde_json::to_value(&tr.header).map_err(crate::value_err)?)?,
    )?;
    let outcome = match &tr.outcome {
        Some(o) => crate::json::to_py(py, &serde_json::to_value(o).map_err(crate::value_err)?)?,
        None => py.None().into_bound(py),
    };
    d.set_item("outcome", outcome)?;
    Ok(d)
}
