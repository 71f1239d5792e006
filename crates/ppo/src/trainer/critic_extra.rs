//! The asymmetric critic's privileged features (`Env::critic_extra`): their running
//! statistics, the normalised features of every env's current state, and the critic's
//! `[obs | features]` input rows.

use crate::config::PpoConfig;
use crate::normalize::{observe_batch, RunningMeanStd};
use crate::vec_env::VecEnv;

use super::normalize_row;

/// Statistics, current features and scratch of the privileged features (all empty when
/// the env has none).
#[derive(Debug, Clone)]
pub(super) struct CriticExtra {
    /// Features per env (0: a symmetric critic).
    pub dim: usize,
    /// Their running statistics, updated as the observations' are.
    pub rms: RunningMeanStd,
    /// Normalised features of every env's current state (`n_envs x dim`).
    pub last: Vec<f32>,
    raw: Vec<f32>,
    terminal: Vec<f32>,
    f64_tmp: Vec<f64>,
    /// `[obs | features]` rows for the critic during rollouts.
    pub rows: Vec<f32>,
}

impl CriticExtra {
    pub fn new(dim: usize, n_envs: usize) -> Self {
        CriticExtra {
            dim,
            rms: RunningMeanStd::new(dim),
            last: vec![0.0; n_envs * dim],
            raw: vec![0.0; n_envs * dim],
            terminal: vec![0.0; n_envs * dim],
            f64_tmp: vec![0.0; n_envs * dim],
            rows: Vec::new(),
        }
    }

    /// Reads every env's current (and terminal) features, updates the statistics with the
    /// current ones and normalises them into `last`, as observations are.
    pub fn observe(&mut self, venv: &VecEnv, cfg: &PpoConfig) {
        if self.dim == 0 {
            return;
        }
        venv.critic_extras(&mut self.raw, &mut self.terminal);
        if cfg.normalize_obs {
            observe_batch(
                &mut self.rms,
                &self.raw,
                cfg.clip_obs,
                cfg.norm_epsilon,
                &mut self.f64_tmp,
                &mut self.last,
            );
        } else {
            self.last.copy_from_slice(&self.raw);
        }
    }

    /// The normalised terminal features of env `e`, into `out`.
    pub fn terminal_of(&self, e: usize, cfg: &PpoConfig, out: &mut [f32]) {
        normalize_row(cfg, &self.rms, &self.terminal[e * self.dim..(e + 1) * self.dim], out);
    }

    /// The critic's input for every env's current state: `obs` itself for a symmetric
    /// critic, else the rows `[obs_i | features_i]`.
    pub fn critic_input<'a>(&'a mut self, obs: &'a [f32], obs_dim: usize) -> &'a [f32] {
        if self.dim == 0 {
            return obs;
        }
        critic_rows(obs, &self.last, obs_dim, self.dim, &mut self.rows);
        &self.rows
    }
}

/// Rows `[obs_i | extra_i]` of the asymmetric critic's input, into `out`.
pub(super) fn critic_rows(obs: &[f32], extra: &[f32], od: usize, pd: usize, out: &mut Vec<f32>) {
    out.clear();
    for (o, e) in obs.chunks_exact(od).zip(extra.chunks_exact(pd)) {
        out.extend_from_slice(o);
        out.extend_from_slice(e);
    }
}
