//! Training checkpoints: everything a run needs to continue exactly, written beside the
//! weights, and a trainer rebuilt from them.

use std::path::Path;

use crate::checkpoint::{self, CheckpointMeta, TrainingState};
use crate::env::EnvFactory;
use crate::error::{CheckpointError, PpoError};
use crate::vec_env::RngState;

use super::Trainer;

impl Trainer {
    /// Writes a checkpoint directory (`model.safetensors` + `model.json`) atomically,
    /// with the full training state for exact resume.
    pub fn save_checkpoint(&self, dir: &Path, env_meta: &serde_json::Value) -> Result<(), PpoError> {
        let st = TrainingState {
            seed: self.seed,
            progress: self.progress.clone(),
            adam_t: self.adam.t,
            rng: RngState::capture(&self.rng),
            reward_norm: self.rew_norm.clone(),
            envs: self.venv.save_state(),
            last_obs: self.last_obs.clone(),
            last_episode_starts: self.last_episode_starts.clone(),
            bookkeeping: self.bookkeeping.clone(),
            last_critic_extra: self.extra.last.clone(),
            hidden: self.hidden.clone(),
        };
        let meta = CheckpointMeta::new(
            &self.cfg,
            self.venv.obs_dim(),
            self.venv.act_dim(),
            self.venv.low().to_vec(),
            self.venv.high().to_vec(),
            self.obs_rms.clone(),
            env_meta.clone(),
            Some(st),
        );
        let meta = if self.extra.dim > 0 { meta.with_critic_extra(self.extra.rms.clone()) } else { meta };
        checkpoint::save(dir, &self.model, &self.params, Some((&self.adam.m, &self.adam.v)), meta)?;
        Ok(())
    }

    /// Restores a trainer from a checkpoint directory written by
    /// [`Trainer::save_checkpoint`] (config, weights, optimizer, normalisers, RNG
    /// streams, env episodes by replay, counters). Continuing gives bit-identical results
    /// to the uninterrupted run. Returns the trainer and the stored `env_meta`.
    pub fn resume(
        dir: &Path,
        make_env: Box<EnvFactory>,
        make_eval_env: Option<Box<EnvFactory>>,
    ) -> Result<(Trainer, serde_json::Value), PpoError> {
        let loaded = checkpoint::load(dir)?;
        let meta = loaded.meta;
        let st = meta.training.ok_or_else(|| CheckpointError::Mismatch {
            field: "training".into(),
            message: "checkpoint holds no training state (cannot resume)".into(),
        })?;
        let mut t = Trainer::new(meta.config, make_env, make_eval_env, st.seed)?;
        t.check_sizes(meta.obs_dim, meta.act_dim, meta.critic_extra_dim)?;
        let bad =
            |m: String| PpoError::from(CheckpointError::Sidecar { path: dir.to_path_buf(), message: m });
        let (m, v) = loaded.adam.ok_or_else(|| bad("weights file misses the optimizer state".into()))?;
        if st.reward_norm.returns.len() != t.cfg.n_envs
            || st.last_obs.len() != t.last_obs.len()
            || st.hidden.len() != t.hidden.len()
        {
            return Err(bad("training state sizes do not match n_envs / obs_dim / recurrent.hidden".into()));
        }
        t.params = loaded.params;
        t.adam.m = m;
        t.adam.v = v;
        t.adam.t = st.adam_t;
        t.obs_rms = meta.obs_rms;
        t.rew_norm = st.reward_norm;
        t.rng = st.rng.restore().map_err(bad)?;
        t.venv.load_state(&st.envs).map_err(bad)?;
        t.last_obs = st.last_obs;
        t.last_episode_starts = st.last_episode_starts;
        t.hidden = st.hidden;
        t.progress = st.progress;
        t.bookkeeping = st.bookkeeping;
        if let Some(rms) = meta.critic_extra_rms {
            if st.last_critic_extra.len() != t.extra.last.len() {
                return Err(bad(
                    "training state's last_critic_extra does not match n_envs * critic_extra_dim".into(),
                ));
            }
            t.extra.rms = rms;
            t.extra.last = st.last_critic_extra;
        }
        Ok((t, meta.env_meta))
    }

    /// Refuses a checkpoint whose sizes are not this trainer's env's.
    fn check_sizes(
        &self,
        obs_dim: usize,
        act_dim: usize,
        critic_extra_dim: usize,
    ) -> Result<(), CheckpointError> {
        if self.venv.extra_dim() != critic_extra_dim {
            return Err(CheckpointError::Mismatch {
                field: "critic_extra_dim".into(),
                message: format!(
                    "checkpoint's critic sees {critic_extra_dim} privileged features, the env gives {}",
                    self.venv.extra_dim()
                ),
            });
        }
        if self.venv.obs_dim() != obs_dim || self.venv.act_dim() != act_dim {
            return Err(CheckpointError::Mismatch {
                field: "obs_dim".into(),
                message: format!(
                    "checkpoint has obs_dim {obs_dim} act_dim {act_dim}, env has {} and {}",
                    self.venv.obs_dim(),
                    self.venv.act_dim()
                ),
            });
        }
        Ok(())
    }
}
