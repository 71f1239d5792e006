//! trinav-py: the native half of the `trinav` Python package (`trinav._native`).
//!
//! The Python half (`python/trinav/*.py`) builds the Gymnasium and SB3 interfaces on these
//! few objects: a vectorised environment core stepped in one call, scenarios, planners,
//! evaluation, training and traces. Every entry point validates its input and returns a
//! Python exception carrying the Rust message; panics are caught at the boundary
//! ([`guard`]) and raised as `RuntimeError`, so no input can abort the interpreter.
#![warn(missing_docs)]

mod config;
mod evaluate;
mod json;
mod planner;
mod scenario;
mod trace;
mod train;
mod vec_env;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// Runs `f`, turning a panic (a bug in trinav, never an input error) into a Python
/// `RuntimeError` instead of unwinding into the interpreter.
pub(crate) fn guard<T>(what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in {what} (a bug in trinav, please report): {msg}"
            )))
        }
    }
}

/// `anyhow::Error` (with its context chain) as a Python `ValueError`.
pub(crate) fn value_err(e: impl std::fmt::Display) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(e.to_string())
}

/// `anyhow::Error` with its whole context chain (`outer: inner: ...`).
pub(crate) fn chain_err(e: anyhow::Error) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(format!("{e:#}"))
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("PRESETS", trinav_nav::presets::PRESET_NAMES.to_vec())?;
    m.add("SUITES", config::SUITES.to_vec())?;
    m.add("METHODS", trinav_eval::method::MethodId::ALL.map(|m| m.name()).to_vec())?;
    m.add("LEVELS", ["none", "low", "moderate", "high"].to_vec())?;
    m.add("SIZES", [5u32, 20].to_vec())?;
    m.add("PAPER_STEPS", trinav_nav::presets::PAPER_STEPS)?;
    m.add_class::<vec_env::VecEnvCore>()?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<planner::PyPlanner>()?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(train::preset_config, m)?)?;
    m.add_function(wrap_pyfunction!(train::export_policy, m)?)?;
    m.add_function(wrap_pyfunction!(train::policy_act, m)?)?;
    m.add_function(wrap_pyfunction!(trace::read_trace, m)?)?;
    Ok(())
}
