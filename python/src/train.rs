//! `train`: the Rust PPO trainer (`trinav train`) on a preset, with overrides, a callback
//! after every update (SB3 metric names) and resume from a checkpoint.

use crate::config::{env_config, ppo_config};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use trinav_nav::train::{env_meta, TrainEnv, TrainError, TrainRun};
use trinav_ppo::log::COLUMNS;
use trinav_ppo::UpdateLog;

/// One update's statistics under SB3's logger names (`time/fps`, `train/approx_kl`, ...).
fn update_dict<'py>(py: Python<'py>, u: &UpdateLog) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let values = u.row();
    for (k, v) in COLUMNS.iter().zip(values) {
        if let Some(v) = v {
            // Counters stay integers in Python.
            if matches!(*k, "time/iterations" | "time/total_timesteps" | "train/n_updates") {
                d.set_item(*k, v as u64)?;
            } else {
                d.set_item(*k, v)?;
            }
        }
    }
    Ok(d)
}

/// A preset's environment and PPO settings with the caller's overrides (Python dicts)
/// applied and validated.
struct Configs {
    preset: trinav_nav::presets::Preset,
    env: trinav_nav::NavEnvConfig,
    ppo: trinav_ppo::PpoConfig,
    /// Whether PPO overrides were given (a resume refuses settings other than its own).
    ppo_given: bool,
}

impl Configs {
    fn of(
        preset: &str,
        suite: &str,
        env_overrides: Option<&Bound<'_, PyAny>>,
        ppo_overrides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Configs> {
        let env_over = env_overrides.map(|o| crate::json::from_py(o, "env_overrides")).transpose()?;
        let ppo_over = ppo_overrides.map(|o| crate::json::from_py(o, "ppo_overrides")).transpose()?;
        let (p, env) = env_config(preset, suite, env_over.as_ref())?;
        let ppo = ppo_config(&p, ppo_over.as_ref())?;
        Ok(Configs { preset: p, env, ppo, ppo_given: ppo_over.is_some() })
    }
}

/// The preset's environment and PPO settings (with overrides applied and validated) as
/// dicts: `{"env": NavEnvConfig, "ppo": PpoConfig}`.
#[pyfunction]
#[pyo3(signature = (preset, suite = "paper", env_overrides = None, ppo_overrides = None))]
pub fn preset_config<'py>(
    py: Python<'py>,
    preset: &str,
    suite: &str,
    env_overrides: Option<&Bound<'py, PyAny>>,
    ppo_overrides: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let Configs { env, ppo, .. } = Configs::of(preset, suite, env_overrides, ppo_overrides)?;
    let d = PyDict::new(py);
    d.set_item("env", crate::json::to_py(py, &serde_json::to_value(&env).map_err(crate::value_err)?)?)?;
    d.set_item("ppo", crate::json::to_py(py, &serde_json::to_value(&ppo).map_err(crate::value_err)?)?)?;
    Ok(d)
}

/// Trains `preset` with the Rust PPO trainer, exactly as `trinav train --preset PRESET
/// --seed SEED --steps STEPS --out OUT` (same numbers for the same arguments; both start
/// through `trinav_nav::train::TrainRun`), with optional nested overrides of the
/// environment (`NavEnvConfig`) and PPO settings (`PpoConfig`). `callback(metrics: dict)`
/// runs after every update, once its row of `progress.csv` and the `last` checkpoint are
/// written; returning False stops training (resume later from `out/checkpoints/last`).
/// `seed`: default 1. `resume`: a checkpoint directory of an earlier run of the same
/// preset and overrides; it keeps its own seed and PPO settings, and different ones given
/// here are refused. Returns a dict: `total_timesteps`, `best_eval`, `updates` (list of
/// metric dicts), `out`.
#[pyfunction]
#[pyo3(signature = (preset, seed = None, steps = None, out = None, suite = "paper", env_overrides = None, ppo_overrides = None, resume = None, eval_freq = None, eval_episodes = None, checkpoint_freq = 0, callback = None))]
#[allow(clippy::too_many_arguments)]
pub fn train<'py>(
    py: Python<'py>,
    preset: &str,
    seed: Option<u64>,
    steps: Option<u64>,
    out: Option<PathBuf>,
    suite: &str,
    env_overrides: Option<&Bound<'py, PyAny>>,
    ppo_overrides: Option<&Bound<'py, PyAny>>,
    resume: Option<PathBuf>,
    eval_freq: Option<u64>,
    eval_episodes: Option<usize>,
    checkpoint_freq: u64,
    callback: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let Configs { preset: p, env, ppo, ppo_given } =
        Configs::of(preset, suite, env_overrides, ppo_overrides)?;
    if let Some(c) = &callback {
        if !c.bind(py).is_callable() {
            return Err(PyValueError::new_err("callback must be callable (metrics dict -> bool or None)"));
        }
    }
    let defaults = TrainRun::preset(&p);
    let run = TrainRun {
        env: TrainEnv::Nav { env, preset: Some(p.name.to_string()) },
        ppo,
        ppo_given,
        // A new run's default; a resumed one keeps its checkpoint's.
        seed: if resume.is_some() { seed } else { Some(seed.unwrap_or(1)) },
        steps,
        resume,
        out_dir: out.clone(),
        eval_freq: eval_freq.unwrap_or(defaults.eval_freq),
        eval_episodes: eval_episodes.unwrap_or(defaults.eval_episodes),
        checkpoint_freq,
        progress: false,
        ..defaults
    };
    let training = py.detach(|| crate::guard("train (start)", || run.start().map_err(start_err)))?;
    let mut cb_err: Option<PyErr> = None;
    let report = py.detach(|| {
        crate::guard("train", || {
            let mut on_update = |u: &UpdateLog| -> bool {
                let Some(cb) = &callback else { return true };
                Python::attach(|py| {
                    let r = update_dict(py, u).and_then(|d| cb.bind(py).call1((d,)));
                    match r {
                        Ok(v) => {
                            // Only an explicit False stops; None (no return value) goes on.
                            !v.is_instance_of::<pyo3::types::PyBool>() || v.is_truthy().unwrap_or(true)
                        }
                        Err(e) => {
                            cb_err = Some(e);
                            false
                        }
                    }
                })
            };
            training
                .learn_with(&mut on_update)
                .map_err(|e| PyRuntimeError::new_err(format!("training: {:#}", anyhow::Error::from(e))))
        })
    })?;
    if let Some(e) = cb_err {
        return Err(e);
    }
    let summary = report.summary;
    let d = PyDict::new(py);
    d.set_item("total_timesteps", summary.total_timesteps)?;
    d.set_item("best_eval", summary.best_eval)?;
    let ups = pyo3::types::PyList::empty(py);
    for u in &summary.updates {
        ups.append(update_dict(py, u)?)?;
    }
    d.set_item("updates", ups)?;
    d.set_item("out", out.map(|o| o.display().to_string()))?;
    Ok(d)
}

/// A run that could not start, in the Python arguments' terms.
fn start_err(e: TrainError) -> PyErr {
    match e {
        TrainError::SeedChanged { dir, given, stored } => PyValueError::new_err(format!(
            "seed={given} cannot change a resumed run: {} was trained with seed {stored}",
            dir.display()
        )),
        TrainError::PpoChanged { .. } => PyValueError::new_err(
            "ppo_overrides differ from the checkpoint's PPO settings; a resumed run keeps its settings",
        ),
        TrainError::EnvChanged { dir, stored, .. } => PyValueError::new_err(format!(
            "checkpoint {} was trained for another environment (env_meta {stored}: another preset, or \
             other env_overrides); refusing to resume",
            dir.display()
        )),
        e => crate::chain_err(e.into()),
    }
}

/// Writes an inference checkpoint (`model.safetensors` + `model.json`) for `preset` from
/// flat parameters in trinav's layout (actor layers, `log_std`, critic layers; each layer
/// weight `n_out x n_in` row-major then bias, PyTorch's `nn.Linear` layout) and the
/// observation statistics, so a policy trained elsewhere (e.g. by SB3 on `VecNavEnv`) is
/// flown and evaluated by the same Rust code as `policy:DIR`. `ppo_overrides` give the
/// network shape and normalisation settings when they differ from the preset's.
#[pyfunction]
#[pyo3(signature = (dir, preset, params, obs_mean, obs_var, suite = "paper", env_overrides = None, ppo_overrides = None))]
#[allow(clippy::too_many_arguments)]
pub fn export_policy(
    dir: PathBuf,
    preset: &str,
    params: Vec<f32>,
    obs_mean: Vec<f64>,
    obs_var: Vec<f64>,
    suite: &str,
    env_overrides: Option<&Bound<'_, PyAny>>,
    ppo_overrides: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let Configs { preset: p, env, ppo, .. } = Configs::of(preset, suite, env_overrides, ppo_overrides)?;
    let nav = trinav_nav::NavEnv::new(env.clone()).map_err(crate::value_err)?;
    use trinav_ppo::Env;
    let (obs_dim, act_dim) = (nav.obs_dim(), nav.act_dim());
    let model = trinav_ppo::ActorCritic::new(obs_dim, act_dim, &ppo);
    if params.len() != model.param_count() {
        return Err(PyValueError::new_err(format!(
            "params must have {} entries for obs_dim {obs_dim}, act_dim {act_dim} and net_arch {:?}, got {}",
            model.param_count(),
            ppo.net_arch,
            params.len()
        )));
    }
    if obs_mean.len() != obs_dim || obs_var.len() != obs_dim {
        return Err(PyValueError::new_err(format!(
            "obs_mean and obs_var must have obs_dim = {obs_dim} entries"
        )));
    }
    if params.iter().any(|v| !v.is_finite()) || obs_mean.iter().chain(&obs_var).any(|v| !v.is_finite()) {
        return Err(PyValueError::new_err("params, obs_mean and obs_var must be finite"));
    }
    if obs_var.iter().any(|v| *v < 0.0) {
        return Err(PyValueError::new_err("obs_var must be >= 0"));
    }
    let meta = env_meta(&env, Some(p.name)).map_err(crate::value_err)?;
    let rms = trinav_ppo::normalize::RunningMeanStd { mean: obs_mean, var: obs_var, count: 1.0 };
    let cm = trinav_ppo::CheckpointMeta::new(
        &ppo,
        obs_dim,
        act_dim,
        nav.action_low(),
        nav.action_high(),
        rms,
        meta.to_json(),
        None,
    );
    trinav_ppo::checkpoint::save(&dir, &model, &params, None, cm)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("writing {}: {e}", dir.display())))
}

/// Deterministic actions of a checkpoint (`policy:DIR`'s network: observation
/// normalisation with the stored statistics, actor mean, clipped to the bounds) for a batch
/// of raw observations (float32, (n, obs_dim)); returns (n, act_dim) float32. The rows
/// are independent: a recurrent actor acts on each from an episode's first state.
#[pyfunction]
pub fn policy_act<'py>(
    py: Python<'py>,
    dir: PathBuf,
    obs: numpy::PyReadonlyArray2<'py, f32>,
) -> PyResult<Bound<'py, numpy::PyArray2<f32>>> {
    use numpy::PyArrayMethods;
    let mut policy = trinav_ppo::Policy::load(&dir)
        .map_err(|e| PyValueError::new_err(format!("loading policy {}: {e}", dir.display())))?;
    let view = obs.as_array();
    let (n, d) = (view.nrows(), view.ncols());
    if d != policy.obs_dim() {
        return Err(PyValueError::new_err(format!(
            "obs must have shape (n, {}) for this policy, got ({n}, {d})",
            policy.obs_dim()
        )));
    }
    if view.iter().any(|v| !v.is_finite()) {
        return Err(PyValueError::new_err("obs must be finite"));
    }
    let a = policy.act_dim();
    let mut out = vec![0.0f32; n * a];
    let mut row = vec![0.0f32; d];
    for (i, o) in view.outer_iter().enumerate() {
        for (r, v) in row.iter_mut().zip(o.iter()) {
            *r = *v;
        }
        policy.reset();
        policy.act(&row, &mut out[i * a..(i + 1) * a]);
    }
    numpy::PyArray1::from_vec(py, out).reshape([n, a])
}
