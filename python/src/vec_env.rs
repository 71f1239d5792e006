//! `VecEnvCore`: N navigation environments stepped in Rust in one call.
//!
//! It is trinav-ppo's [`VecEnv`] (the one the trainer collects rollouts with: per-env
//! ChaCha8 streams, auto-reset with the terminal observation kept apart, rayon when an env
//! step is expensive), writing straight into NumPy arrays the caller allocated once. The
//! GIL is released while the environments step.

use crate::config::env_config;
use numpy::{PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rand::SeedableRng;
use std::sync::Mutex;
use trinav_nav::NavEnvConfig;
use trinav_ppo::vec_env::{EnvParallelism, EpisodeInfo, VecEnv};
use trinav_ppo::{Env, Step};

/// The stepping state; `None` once closed.
struct Core {
    venv: VecEnv,
    steps: Vec<Step>,
    finished: Vec<Option<EpisodeInfo>>,
    clipped: Vec<f32>,
}

/// N environments of one preset, stepped together (native; use `trinav.VecNavEnv`).
#[pyclass(module = "trinav._native", name = "VecEnvCore")]
pub struct VecEnvCore {
    cfg: NavEnvConfig,
    preset: String,
    suite: String,
    num_envs: usize,
    obs_dim: usize,
    low: Vec<f32>,
    high: Vec<f32>,
    obs_low: Vec<f32>,
    obs_high: Vec<f32>,
    parallelism: EnvParallelism,
    execution_sshape: bool,
    core: Mutex<Option<Core>>,
}

fn parallelism(name: &str) -> PyResult<EnvParallelism> {
    match name {
        "auto" => Ok(EnvParallelism::Auto),
        "always" => Ok(EnvParallelism::Always),
        "never" => Ok(EnvParallelism::Never),
        o => Err(PyValueError::new_err(format!("parallel: `{o}` is not one of auto, always, never"))),
    }
}

/// Bounds of each observation entry, from the state layout (SPEC 8): grid features in
/// [-1, 1]; l, l(t-1) in [0, 1]; Psi in [0, 1] (or [-1, 1] signed); normalised ranges in [0, 1].
fn obs_bounds(cfg: &NavEnvConfig, obs_dim: usize, beams: usize) -> (Vec<f32>, Vec<f32>) {
    let psi_lo = if cfg.signed_bearing { -1.0 } else { 0.0 };
    let terms = [0.0, psi_lo, 0.0, psi_lo];
    let mut low = Vec::with_capacity(obs_dim);
    if cfg.use_map {
        let ranges = if cfg.map_with_ranges { 2 * beams } else { 0 };
        let features = obs_dim - 4 - ranges;
        low.extend(std::iter::repeat_n(-1.0, features));
        low.extend(terms);
        low.extend(std::iter::repeat_n(0.0, ranges));
    } else {
        low.extend(terms);
        low.extend(std::iter::repeat_n(0.0, obs_dim - 4));
    }
    (low, vec![1.0; obs_dim])
}

impl VecEnvCore {
    fn build(&self, seed: u64) -> PyResult<Core> {
        let factory = trinav_nav::train::factory(&self.cfg);
        let mut venv = VecEnv::new(&*factory, self.num_envs, seed).map_err(crate::value_err)?;
        venv.parallelism = self.parallelism;
        let n = self.num_envs;
        Ok(Core {
            steps: vec![Step { reward: 0.0, terminated: false, truncated: false, success: None }; n],
            finished: vec![None; n],
            clipped: vec![0.0; n * venv.act_dim()],
            venv,
        })
    }

    /// Every action must be finite; the error names the environment and the bounds.
    fn check_finite(&self, act: &[f32]) -> PyResult<()> {
        let Some(i) = act.iter().position(|a| !a.is_finite()) else { return Ok(()) };
        let a = self.low.len();
        Err(PyValueError::new_err(format!(
            "actions must be finite: env {} has {} (yaw rate, allowed [{}, {}] rad/s)",
            i / a,
            act[i],
            self.low[i % a],
            self.high[i % a]
        )))
    }

    fn closed_err() -> PyErr {
        PyRuntimeError::new_err("this environment is closed; make a new one")
    }
}

#[pymethods]
impl VecEnvCore {
    /// `num_envs` environments of `preset` on `suite`, seeded with `seed` (env i draws its
    /// episodes from ChaCha8 stream i + 1 of `seed`, as in `trinav train`).
    /// `env_overrides`: nested dict of `NavEnvConfig` fields. `parallel`: auto (rayon
    /// only when an env step costs more than 20 us), always or never.
    #[new]
    #[pyo3(signature = (preset, suite = "paper", num_envs = 1, seed = 0, env_overrides = None, parallel = "auto"))]
    fn new(
        preset: &str,
        suite: &str,
        num_envs: usize,
        seed: u64,
        env_overrides: Option<&Bound<'_, PyAny>>,
        parallel: &str,
    ) -> PyResult<Self> {
        crate::guard("VecEnvCore()", || {
            if num_envs == 0 || num_envs > 65_536 {
                return Err(PyValueError::new_err(format!("num_envs must be in [1, 65536], got {num_envs}")));
            }
            let over = env_overrides.map(|o| crate::json::from_py(o, "env_overrides")).transpose()?;
            let (p, cfg) = env_config(preset, suite, over.as_ref())?;
            let probe = trinav_nav::NavEnv::new(cfg.clone()).map_err(crate::value_err)?;
            let beams =
                trinav_nav::env::sample_world(&cfg.world, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0))
                    .0
                    .sensors
                    .beams
                    .len();
            let obs_dim = probe.obs_dim();
            let (obs_low, obs_high) = obs_bounds(&cfg, obs_dim, beams);
            let mut me = VecEnvCore {
                preset: p.name.to_string(),
                suite: suite.to_string(),
                num_envs,
                obs_dim,
                low: probe.action_low(),
                high: probe.action_high(),
                obs_low,
                obs_high,
                parallelism: parallelism(parallel)?,
                execution_sshape: p.execution_sshape.is_some(),
                cfg,
                core: Mutex::new(None),
            };
            let core = me.build(seed)?;
            me.core = Mutex::new(Some(core));
            Ok(me)
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }
    /// Observation length.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// Action length (1: the yaw rate).
    #[getter]
    fn act_dim(&self) -> usize {
        self.low.len()
    }
    /// Action bounds (rad/s).
    #[getter]
    fn action_low(&self) -> Vec<f32> {
        self.low.clone()
    }
    /// Action bounds (rad/s).
    #[getter]
    fn action_high(&self) -> Vec<f32> {
        self.high.clone()
    }
    /// Observation bounds.
    #[getter]
    fn obs_low(&self) -> Vec<f32> {
        self.obs_low.clone()
    }
    /// Observation bounds.
    #[getter]
    fn obs_high(&self) -> Vec<f32> {
        self.obs_high.clone()
    }
    /// Preset name.
    #[getter]
    fn preset(&self) -> &str {
        &self.preset
    }
    /// Suite name.
    #[getter]
    fn suite(&self) -> &str {
        &self.suite
    }
    /// Whether the preset flies with S-shape sensing added at execution (not applied in
    /// the environment, which is the training environment).
    #[getter]
    fn execution_sshape(&self) -> bool {
        self.execution_sshape
    }
    /// The effective environment configuration (`NavEnvConfig`) as a dict.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::json::to_py(py, &serde_json::to_value(&self.cfg).map_err(crate::value_err)?)
    }
    /// Whether `close()` was called.
    #[getter]
    fn closed(&self) -> bool {
        self.core.lock().map(|c| c.is_none()).unwrap_or(true)
    }

    /// Resets every environment and writes the first observations into `obs`
    /// (float32, shape (num_envs, obs_dim)). With a seed, the environments' streams restart
    /// from it (same seed, same episodes); without, they continue.
    #[pyo3(signature = (obs, seed = None))]
    fn reset(&self, py: Python<'_>, mut obs: PyReadwriteArray2<'_, f32>, seed: Option<u64>) -> PyResult<()> {
        check_shape("obs", obs.as_array().shape(), self.num_envs, self.obs_dim)?;
        if !obs.as_array().is_standard_layout() {
            return Err(PyValueError::new_err("obs must be C-contiguous"));
        }
        let fresh = seed.map(|s| self.build(s)).transpose()?;
        let out = obs.as_slice_mut().map_err(|_| PyValueError::new_err("obs must be C-contiguous"))?;
        py.detach(|| {
            crate::guard("reset", || {
                let mut g = self.core.lock().map_err(|_| Self::closed_err())?;
                if g.is_none() {
                    return Err(Self::closed_err());
                }
                if let Some(core) = fresh {
                    *g = Some(core);
                }
                let core = g.as_mut().ok_or_else(Self::closed_err)?;
                core.venv.reset_all(out);
                Ok(())
            })
        })
    }

    /// Steps every environment with its row of `actions` (float32, (num_envs, act_dim),
    /// finite; clipped to the bounds) and writes, per environment: the next observation
    /// (after auto-reset) into `obs`, the reward, terminated and truncated flags, and for
    /// an episode that ended: its terminal observation into `terminal_obs`, `success`
    /// (1 / 0; -1 where no episode ended), the episode's raw return and length (NaN and
    /// -1 where no episode ended).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f32>,
        mut obs: PyReadwriteArray2<'_, f32>,
        mut rewards: PyReadwriteArray1<'_, f32>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut terminal_obs: PyReadwriteArray2<'_, f32>,
        mut success: PyReadwriteArray1<'_, i8>,
        mut ep_return: PyReadwriteArray1<'_, f64>,
        mut ep_len: PyReadwriteArray1<'_, i64>,
    ) -> PyResult<()> {
        let n = self.num_envs;
        check_shape("actions", actions.as_array().shape(), n, self.low.len())?;
        check_shape("obs", obs.as_array().shape(), n, self.obs_dim)?;
        check_shape("terminal_obs", terminal_obs.as_array().shape(), n, self.obs_dim)?;
        check_lengths(
            n,
            [
                ("rewards", rewards.as_array().len()),
                ("terminated", terminated.as_array().len()),
                ("truncated", truncated.as_array().len()),
                ("success", success.as_array().len()),
                ("ep_return", ep_return.as_array().len()),
                ("ep_len", ep_len.as_array().len()),
            ],
        )?;
        let contiguous = |_| PyValueError::new_err("every array passed to step must be C-contiguous");
        // A Fortran-ordered 2-D array is contiguous too, but its rows are not environments.
        if !(actions.as_array().is_standard_layout()
            && obs.as_array().is_standard_layout()
            && terminal_obs.as_array().is_standard_layout())
        {
            return Err(PyValueError::new_err("every array passed to step must be C-contiguous"));
        }
        let act = actions.as_slice().map_err(contiguous)?;
        self.check_finite(act)?;
        let obs = obs.as_slice_mut().map_err(contiguous)?;
        let term_obs = terminal_obs.as_slice_mut().map_err(contiguous)?;
        let rew = rewards.as_slice_mut().map_err(contiguous)?;
        let term = terminated.as_slice_mut().map_err(contiguous)?;
        let trunc = truncated.as_slice_mut().map_err(contiguous)?;
        let succ = success.as_slice_mut().map_err(contiguous)?;
        let ret = ep_return.as_slice_mut().map_err(contiguous)?;
        let len = ep_len.as_slice_mut().map_err(contiguous)?;
        let (low, high) = (&self.low, &self.high);
        py.detach(|| {
            crate::guard("step", || {
                let mut g = self.core.lock().map_err(|_| Self::closed_err())?;
                let core = g.as_mut().ok_or_else(Self::closed_err)?;
                let a = low.len();
                for (i, (c, x)) in core.clipped.iter_mut().zip(act).enumerate() {
                    *c = x.clamp(low[i % a], high[i % a]);
                }
                core.venv.step(&core.clipped, obs, term_obs, &mut core.steps, &mut core.finished);
                for i in 0..n {
                    let s = core.steps[i];
                    rew[i] = s.reward;
                    term[i] = s.terminated;
                    trunc[i] = s.truncated;
                    match core.finished[i] {
                        Some(e) => {
                            succ[i] = e.success.map_or(-1, i8::from);
                            ret[i] = e.ret;
                            len[i] = e.len as i64;
                        }
                        None => {
                            succ[i] = -1;
                            ret[i] = f64::NAN;
                            len[i] = -1;
                        }
                    }
                }
                Ok(())
            })
        })
    }

    /// Releases the environments; any later reset or step raises `RuntimeError`.
    fn close(&self) {
        if let Ok(mut g) = self.core.lock() {
            *g = None;
        }
    }
}

/// Every named per-environment array must have one entry per environment.
fn check_lengths<const K: usize>(n: usize, arrays: [(&str, usize); K]) -> PyResult<()> {
    for (name, len) in arrays {
        if len != n {
            return Err(PyValueError::new_err(format!("{name} must have length num_envs = {n}, got {len}")));
        }
    }
    Ok(())
}

fn check_shape(name: &str, shape: &[usize], rows: usize, cols: usize) -> PyResult<()> {
    if shape != [rows, cols] {
        return Err(PyValueError::new_err(format!("{name} must have shape ({rows}, {cols}), got {shape:?}")));
    }
    Ok(())
}
