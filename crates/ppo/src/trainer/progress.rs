//! The trainer's counters and the learn loop's bookkeeping: plain values the trainer owns
//! and a checkpoint stores as they are (flattened into `TrainingState`, so each field is
//! a key of the sidecar's `training` object).
//!
//! They are two types, not one, because the sidecar's `training` object has a fixed key
//! order in which the optimizer, RNG and environment snapshots sit between the two
//! groups, and a sidecar read and written again must come out unchanged (the shipped
//! policies' do: `tests/checkpoint_format.rs`).

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::vec_env::EpisodeInfo;

/// Finished episodes kept for `rollout/ep_rew_mean` and `rollout/ep_len_mean` (SB3's
/// `stats_window_size`).
pub const EPISODE_WINDOW: usize = 100;

/// How far a run has come and how long it is.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Run length in env steps: the horizon of the linear learning-rate and imitation
    /// schedules (0 before the first update).
    pub total_timesteps: u64,
    /// Env steps done.
    pub num_timesteps: u64,
    /// Epochs run (SB3 `n_updates`).
    pub n_updates: u64,
    /// Updates (rollout + epochs) run.
    pub iteration: u64,
}

/// What the learn loop keeps between updates: recent episodes, the evaluation and
/// checkpoint schedule, the best evaluation.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Bookkeeping {
    /// The last [`EPISODE_WINDOW`] finished episodes (raw return, length), oldest first.
    pub ep_info: VecDeque<(f64, u64)>,
    /// Env steps at which the next evaluation is due.
    pub next_eval: u64,
    /// Env steps at which the next periodic checkpoint is due.
    pub next_checkpoint: u64,
    /// Best evaluation mean reward so far.
    pub best_eval: Option<f64>,
}

impl Bookkeeping {
    /// Adds a finished episode, dropping the oldest beyond [`EPISODE_WINDOW`].
    pub fn record_episode(&mut self, info: EpisodeInfo) {
        if self.ep_info.len() == EPISODE_WINDOW {
            self.ep_info.pop_front();
        }
        self.ep_info.push_back((info.ret, info.len));
    }

    /// Mean raw return and mean length of the kept episodes (none before the first ends).
    pub fn episode_means(&self) -> Option<(f64, f64)> {
        if self.ep_info.is_empty() {
            return None;
        }
        let k = self.ep_info.len() as f64;
        let ret = self.ep_info.iter().map(|e| e.0).sum::<f64>() / k;
        let len = self.ep_info.iter().map(|e| e.1 as f64).sum::<f64>() / k;
        Some((ret, len))
    }
}
