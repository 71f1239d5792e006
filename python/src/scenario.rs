//! `Scenario`: a world (TOML file, suite cell or training world), as data, rendered, and
//! flown by a planner for one episode.

use crate::config::{check_suite, level, suite_size};
use crate::planner::PyPlanner;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use trinav_sim::{
    run_episode_with, write_trace, DynamicsKind, EpisodeOptions, Scenario, Sim, SimOptions, TraceHeader,
};

/// A world: workspace, start, targets, obstacles with their motion, vehicle, sensors.
#[pyclass(module = "trinav._native", name = "Scenario", from_py_object)]
#[derive(Clone)]
pub struct PyScenario {
    pub(crate) inner: Scenario,
}

fn scenario_err(e: trinav_sim::ScenarioError) -> PyErr {
    crate::chain_err(anyhow::Error::from(e))
}

pub(crate) fn dynamics(name: &str) -> PyResult<DynamicsKind> {
    name.parse().map_err(|e: String| PyValueError::new_err(format!("dynamics: {e}")))
}

#[pymethods]
impl PyScenario {
    /// Reads and validates a TOML scenario file (docs/scenario-format.md).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Ok(Self { inner: Scenario::load(&path).map_err(scenario_err)? })
    }

    /// Parses and validates TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Self { inner: Scenario::from_toml_str(text).map_err(scenario_err)? })
    }

    /// Builds and validates a scenario from a dict with the TOML format's fields.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = crate::json::from_py(d, "scenario")?;
        let inner: Scenario =
            serde_json::from_value(v).map_err(|e| PyValueError::new_err(format!("scenario: {e}")))?;
        inner.validate().map_err(scenario_err)?;
        Ok(Self { inner })
    }

    /// A cell of a scenario suite: size 5 or 20 (m), level none / low / moderate / high,
    /// layout seed. The evaluation uses layout seeds from 0; training draws from 2^32 on.
    #[staticmethod]
    #[pyo3(signature = (size, level_name, seed = 0, suite = "paper"))]
    fn suite_cell(size: u32, level_name: &str, seed: u64, suite: &str) -> PyResult<Self> {
        let suite = check_suite(suite)?;
        let (s, l) = (suite_size(size)?, level(level_name)?);
        crate::guard("Scenario.suite_cell", || Ok(Self { inner: suite.cell(s, l, seed) }))
    }

    /// The paper's training world: 20 x 20 m, 16 static cylinders, layout from `seed`.
    #[staticmethod]
    #[pyo3(signature = (seed = 0))]
    fn training_world(seed: u64) -> Self {
        Self { inner: trinav_sim::training_world(seed) }
    }

    /// Scenario name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Number of targets.
    #[getter]
    fn num_targets(&self) -> usize {
        self.inner.targets.len()
    }

    /// The scenario as a dict (the TOML format's fields).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::json::to_py(py, &serde_json::to_value(&self.inner).map_err(crate::value_err)?)
    }

    /// The scenario as TOML text (parses back to an equal scenario).
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// Writes the scenario as a TOML file.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        std::fs::write(&path, self.inner.to_toml_string())
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("writing {}: {e}", path.display())))
    }

    /// Renders the world at t = 0 (obstacles, movement ranges, start, targets) and the
    /// given trajectories (label -> sequence of (x, y)) to a PNG `width` pixels wide, and an
    /// SVG beside it.
    #[pyo3(signature = (path, width = 800, trajectories = None))]
    fn render(&self, path: PathBuf, width: u32, trajectories: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        if !(200..=8192).contains(&width) {
            return Err(PyValueError::new_err(format!("width must be in [200, 8192] pixels, got {width}")));
        }
        let mut trajs = Vec::new();
        if let Some(d) = trajectories {
            for (k, v) in d.iter() {
                let label: String = k.extract()?;
                let points: Vec<(f64, f64)> = v.extract().map_err(|_| {
                    PyValueError::new_err(format!("trajectory `{label}` must be a sequence of (x, y) pairs"))
                })?;
                trajs.push(trinav_viz::trajectories::Trajectory::of_points(label, &points));
            }
        }
        let world = trinav_viz::convert::world_of(&self.inner, 0.0);
        crate::guard("Scenario.render", || {
            trinav_viz::trajectories::write_world(&world, &trajs, &self.inner.name, width, &path)
                .map(|_| ())
                .map_err(crate::value_err)
        })
    }

    /// Flies `planner` (a `Planner` or a method name) to target `target` for one episode.
    /// Returns a dict: outcome fields and per-step NumPy arrays (as `read_trace`). With
    /// `trace`, also writes the JSON Lines trace (docs/trace-format.md).
    #[pyo3(signature = (planner, target = 0, seed = 0, noise = true, dynamics_name = "kinematic", trace = None, timing = true))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        planner: &Bound<'py, PyAny>,
        target: usize,
        seed: u64,
        noise: bool,
        dynamics_name: &str,
        trace: Option<PathBuf>,
        timing: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let opts = SimOptions { dynamics: dynamics(dynamics_name)?, sensor_noise: noise, seed };
        if target >= self.inner.targets.len() {
            return Err(PyValueError::new_err(format!(
                "target {target} is out of range: this scenario has {} target(s)",
                self.inner.targets.len()
            )));
        }
        // A method name builds a planner for this call; a `Planner` object is used (and
        // reset) in place.
        let mut own = match planner.extract::<String>() {
            Ok(name) => Some(PyPlanner::make(&name, &self.inner, None)?),
            Err(_) => None,
        };
        let shared = match own {
            Some(_) => None,
            None => Some(
                planner
                    .cast::<PyPlanner>()
                    .map_err(|_| {
                        pyo3::exceptions::PyTypeError::new_err(
                            "planner must be a trinav.Planner or a method name",
                        )
                    })?
                    .borrow(),
            ),
        };
        let mut lock = None;
        let p: &mut dyn trinav_core::Planner = match (&mut own, &shared) {
            (Some(p), _) => p.as_mut(),
            (None, Some(r)) => lock.insert(r.lock()?).as_mut(),
            (None, None) => {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "planner must be a trinav.Planner or a method name",
                ))
            }
        };
        let sc = &self.inner;
        let (header, summary) = py.detach(|| {
            crate::guard("Scenario.simulate", || {
                let mut sim = Sim::new(sc, target, &opts).map_err(crate::value_err)?;
                let header = TraceHeader::new(&sim, &p.name());
                let eo = EpisodeOptions { record: true, time_planner: timing };
                p.reset();
                let s = run_episode_with(&mut sim, p, &eo).map_err(crate::value_err)?;
                Ok((header, s))
            })
        })?;
        if let Some(p) = &trace {
            write_trace(p, &header, &summary).map_err(|e| crate::chain_err(anyhow::Error::from(e)))?;
        }
        let out = crate::trace::records_to_dict(py, &summary.records)?;
        let outcome = trinav_sim::TraceOutcome::of(&summary);
        out.set_item(
            "outcome",
            crate::json::to_py(py, &serde_json::to_value(&outcome).map_err(crate::value_err)?)?,
        )?;
        out.set_item(
            "header",
            crate::json::to_py(py, &serde_json::to_value(&header).map_err(crate::value_err)?)?,
        )?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        let w = &self.inner.workspace;
        format!(
            "Scenario(name={:?}, workspace=({}, {}, {}, {}), obstacles={}, targets={})",
            self.inner.name,
            w.x_min,
            w.x_max,
            w.y_min,
            w.y_max,
            self.inner.obstacles.len(),
            self.inner.targets.len()
        )
    }
}
