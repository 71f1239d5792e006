//! `Planner`: any planner of the registry (`mpc`, `dwa`, `ppo-standard`, `policy:DIR`,
//! `NAME+sshape`, `NAME+fence`, ...) as an object, one `plan` call per control step.

use crate::scenario::PyScenario;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};
use trinav_core::{Planner, PlannerInput, Pose2, Vec2};
use trinav_eval::registry::{default_policies_dir, Registry};
use trinav_eval::runner::PlannerFactory;
use trinav_sim::{Scenario, World};

/// A planner built for a scenario's sensors, vehicle and workspace.
#[pyclass(module = "trinav._native", name = "Planner")]
pub struct PyPlanner {
    method: String,
    scenario: Scenario,
    world: World,
    inner: Mutex<Box<dyn Planner>>,
}

impl PyPlanner {
    /// Builds `method` for `scenario` through the registry.
    pub(crate) fn make(
        method: &str,
        scenario: &Scenario,
        policies: Option<PathBuf>,
    ) -> PyResult<Box<dyn Planner>> {
        let registry = Registry::new(policies.unwrap_or_else(default_policies_dir));
        crate::guard("Planner()", || registry.make(method, scenario).map_err(crate::chain_err))
    }

    /// The planner, locked for one call.
    pub(crate) fn lock(&self) -> PyResult<MutexGuard<'_, Box<dyn Planner>>> {
        self.inner
            .lock()
            .map_err(|_| PyRuntimeError::new_err("this planner failed in an earlier call; make a new one"))
    }
}

/// The world a planner is built for when none is given: a cell of the paper suite
/// (20 x 20 m, low congestion, layout 0) with the default vehicle and three beams.
fn default_scenario() -> Scenario {
    trinav_sim::Suite::Paper.cell(trinav_sim::SuiteSize::S20, trinav_sim::Level::Low, 0)
}

#[pymethods]
impl PyPlanner {
    /// `method`: a name as in `trinav eval --methods`. `scenario`: the world it flies in
    /// (its beams, vehicle limits and workspace; default a 20 x 20 m suite cell).
    /// `policies_dir`: where the shipped policies are (default `$TRINAV_POLICIES`, else
    /// `./policies`, else the source tree's).
    #[new]
    #[pyo3(signature = (method, scenario = None, policies_dir = None))]
    fn new(
        method: &str,
        scenario: Option<PyRef<'_, PyScenario>>,
        policies_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        let scenario = scenario.map(|s| s.inner.clone()).unwrap_or_else(default_scenario);
        let planner = Self::make(method, &scenario, policies_dir)?;
        Ok(Self {
            method: method.to_string(),
            world: World::new(scenario.workspace, &scenario.obstacles),
            scenario,
            inner: Mutex::new(planner),
        })
    }

    /// The method name as given.
    #[getter]
    fn method(&self) -> &str {
        &self.method
    }

    /// The planner's own name (as in traces and tables).
    #[getter]
    fn name(&self) -> PyResult<String> {
        Ok(self.lock()?.name())
    }

    /// Starts a new episode (clears the grid map, the warm start, ...).
    fn reset(&self) -> PyResult<()> {
        let mut p = self.lock()?;
        crate::guard("Planner.reset", || {
            p.reset();
            Ok(())
        })
    }

    /// The yaw-rate command (rad/s, before the simulator's clipping) for one control step.
    /// `x, y, yaw`: estimated pose (m, rad, world frame); `ranges`: one reading per beam of
    /// the scenario in its order (m; None, NaN or inf for no return); `target`: (x, y);
    /// `t`: episode time (s); `step`: control step index. The oracle sees the scenario's
    /// obstacles at time `t`.
    #[pyo3(signature = (x, y, yaw, ranges, target, t = 0.0, step = 0))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        x: f64,
        y: f64,
        yaw: f64,
        ranges: Vec<Option<f64>>,
        target: (f64, f64),
        t: f64,
        step: usize,
    ) -> PyResult<f64> {
        let base = self.method.split(['+', ':']).next().unwrap_or("");
        if base == "oracle-seen" || base == "oracle-seen-still" {
            // Readings passed in by hand carry no record of what they returned from.
            return Err(PyValueError::new_err(format!(
                "{base} needs the simulator's record of which obstacle each reading came \
                 from, which readings passed to plan() do not carry; fly it with \
                 Scenario.simulate or trinav.evaluate"
            )));
        }
        let sc = &self.scenario;
        let beams = &sc.sensors.beams;
        if ranges.len() != beams.len() {
            return Err(PyValueError::new_err(format!(
                "ranges must have one reading per beam: this scenario has {} beams, got {}",
                beams.len(),
                ranges.len()
            )));
        }
        for (name, v) in
            [("x", x), ("y", y), ("yaw", yaw), ("target x", target.0), ("target y", target.1), ("t", t)]
        {
            if !v.is_finite() {
                return Err(PyValueError::new_err(format!("{name} must be finite, got {v}")));
            }
        }
        if let Some(r) = ranges.iter().flatten().find(|r| r.is_finite() && **r < 0.0) {
            return Err(PyValueError::new_err(format!(
                "ranges must be >= 0 m (or None for no return), got {r}"
            )));
        }
        let ranges: Vec<Option<f64>> = ranges.into_iter().map(|r| r.filter(|v| v.is_finite())).collect();
        let mut p = self.lock()?;
        crate::guard("Planner.plan", || {
            let mut world = self.world.clone();
            world.set_time(t);
            let input = PlannerInput {
                t,
                step,
                pose: Pose2::new(x, y, yaw),
                ranges: &ranges,
                beams,
                max_range: sc.sensors.max_range,
                target: Vec2::new(target.0, target.1),
                speed: sc.vehicle.speed,
                r_min: sc.vehicle.r_min,
                r_max: sc.vehicle.r_max,
                dt: sc.vehicle.dt,
                oracle: Some(&world),
            };
            Ok(p.plan(&input))
        })
    }

    fn __repr__(&self) -> String {
        format!("Planner({:?})", self.method)
    }
}
