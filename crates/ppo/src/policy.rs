//! Inference-only policy loaded from a checkpoint.

use std::path::Path;

use crate::checkpoint::{self, CheckpointMeta};
use crate::error::CheckpointError;
use crate::model::{ActorCritic, ActorWorkspace};
use crate::normalize::normalize_obs;

/// Deterministic policy (SB3 `predict(deterministic=True)`): normalises the raw
/// observation with the checkpoint's statistics (when the run normalised observations),
/// runs the actor and writes the mean action clipped to the action bounds.
/// [`Policy::act`] does not allocate. A recurrent actor keeps its state from one
/// [`Policy::act`] to the next; [`Policy::reset`] starts an episode.
#[derive(Debug, Clone)]
pub struct Policy {
    meta: CheckpointMeta,
    params: Vec<f32>,
    ws: ActorWorkspace,
    norm: Vec<f32>,
    hidden: Vec<f32>,
    model: ActorCritic,
}

impl Policy {
    /// Loads a checkpoint directory (e.g. `out/checkpoints/best`), validating it (see
    /// [`checkpoint::load`]).
    pub fn load(path: &Path) -> Result<Policy, CheckpointError> {
        let loaded = checkpoint::load(path)?;
        let meta = loaded.meta;
        let model = meta.model();
        let params = model.split(&loaded.params).0.to_vec();
        let ws = model.actor_workspace(1);
        let hidden = vec![0.0; model.hidden_dim()];
        Ok(Policy { norm: vec![0.0; meta.obs_dim], meta, params, ws, hidden, model })
    }

    /// Starts an episode: a recurrent actor's state back to zeros (nothing for a
    /// feedforward one).
    pub fn reset(&mut self) {
        self.hidden.fill(0.0);
    }

    /// Whether the actor is recurrent (its action depends on the observations before).
    pub fn is_recurrent(&self) -> bool {
        self.model.recurrent.is_some()
    }

    /// Refuses a policy whose sizes differ from what the caller's environment provides.
    pub fn check_dims(&self, obs_dim: usize, act_dim: usize) -> Result<(), CheckpointError> {
        if obs_dim != self.meta.obs_dim || act_dim != self.meta.act_dim {
            return Err(CheckpointError::Mismatch {
                field: "obs_dim".into(),
                message: format!(
                    "policy expects obs_dim {} act_dim {}, environment has {obs_dim} and {act_dim}",
                    self.meta.obs_dim, self.meta.act_dim
                ),
            });
        }
        Ok(())
    }

    /// Writes the deterministic action for `raw_obs` (length `obs_dim`) into `out`
    /// (length `act_dim`); a recurrent actor advances its state.
    pub fn act(&mut self, raw_obs: &[f32], out: &mut [f32]) {
        let c = &self.meta.config;
        if c.normalize_obs {
            normalize_obs(&self.meta.obs_rms, raw_obs, c.clip_obs, c.norm_epsilon, &mut self.norm);
        } else {
            self.norm.copy_from_slice(raw_obs);
        }
        self.model.actor_step(&self.params, &self.norm, 1, &mut self.hidden, &mut self.ws);
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.ws.output()[j].clamp(self.meta.action_low[j], self.meta.action_high[j]);
        }
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.meta.obs_dim
    }
    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.meta.act_dim
    }
    /// Parameters of the trained model (actor + log_std + critic; 17,283 for the paper's
    /// 68-input network), the figure the paper's model-efficiency table reports.
    pub fn param_count(&self) -> usize {
        self.model.param_count()
    }
    /// Parameters used at inference (actor only).
    pub fn actor_param_count(&self) -> usize {
        self.model.actor_param_count()
    }
    /// Bytes of the model's parameters as f32 (`4 * param_count`).
    pub fn size_bytes(&self) -> usize {
        4 * self.param_count()
    }
    /// The caller-provided environment description stored with the checkpoint.
    pub fn env_meta(&self) -> &serde_json::Value {
        &self.meta.env_meta
    }
    /// The whole sidecar.
    pub fn meta(&self) -> &CheckpointMeta {
        &self.meta
    }
}
