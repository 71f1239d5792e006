//! SB3 `train`: `n_epochs` passes of shuffled minibatches over the rollout, the
//! learning-rate and imitation schedules, and the update's statistics.

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::config::{BcObjective, LrSchedule, PpoConfig};
use crate::error::PpoError;
use crate::log::COLUMNS;
use crate::loss::{explained_variance, normalize_advantages};
use crate::model::ActorCritic;
use crate::optim::clip_grad_norm;

use super::minibatch::{minibatch_gradient, GradWorkspace, LossCoefs, MbStats, Minibatch};
use super::Trainer;

/// Anchors each minibatch reads at most ([`crate::PpoConfig::anchor_coef`]).
pub const ANCHORS_PER_MINIBATCH: usize = 32;

/// Statistics of one update, SB3 names (one CSV row).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UpdateLog {
    /// `time/iterations`.
    pub iteration: u64,
    /// `time/total_timesteps`.
    pub total_timesteps: u64,
    /// `time/fps` (env steps per second since `learn` started).
    pub fps: f64,
    /// `time/time_elapsed` (s).
    pub time_elapsed: f64,
    /// `rollout/ep_rew_mean` over the last 100 finished episodes (raw reward).
    pub ep_rew_mean: Option<f64>,
    /// `rollout/ep_len_mean`.
    pub ep_len_mean: Option<f64>,
    /// `train/value_loss` (mean over minibatches).
    pub value_loss: f64,
    /// `train/policy_gradient_loss`.
    pub policy_gradient_loss: f64,
    /// `train/entropy_loss` (negative entropy).
    pub entropy_loss: f64,
    /// `train/loss` (last minibatch's total loss).
    pub loss: f64,
    /// `train/approx_kl`.
    pub approx_kl: f64,
    /// `train/clip_fraction`.
    pub clip_fraction: f64,
    /// `train/explained_variance`.
    pub explained_variance: f64,
    /// `train/std` (mean of exp(log_std)).
    pub std: f64,
    /// `train/learning_rate`.
    pub learning_rate: f64,
    /// `train/n_updates` (epochs run so far).
    pub n_updates: u64,
    /// `eval/mean_reward` when an evaluation ran after this update.
    pub eval_mean_reward: Option<f64>,
    /// `eval/success_rate` when evaluated and the env reports success.
    pub eval_success_rate: Option<f64>,
    /// `train/bc_loss`: mean squared gap between the policy's mean and the teacher's
    /// action on the rollout's labelled states (only while imitating).
    pub bc_loss: Option<f64>,
}

impl UpdateLog {
    /// The values in [`COLUMNS`] order (`progress.csv`'s row).
    pub fn row(&self) -> [Option<f64>; COLUMNS.len()] {
        [
            Some(self.iteration as f64),
            Some(self.total_timesteps as f64),
            Some(self.fps),
            Some(self.time_elapsed),
            self.ep_rew_mean,
            self.ep_len_mean,
            Some(self.value_loss),
            Some(self.policy_gradient_loss),
            Some(self.entropy_loss),
            Some(self.loss),
            Some(self.approx_kl),
            Some(self.clip_fraction),
            Some(self.explained_variance),
            Some(self.std),
            Some(self.learning_rate),
            Some(self.n_updates as f64),
            self.eval_mean_reward,
            self.eval_success_rate,
            self.bc_loss,
        ]
    }
}

/// What the epochs need besides the rollout, allocated once.
#[derive(Debug, Clone)]
pub(super) struct UpdateScratch {
    grad_ws: GradWorkspace,
    mb: Minibatch,
    /// The epoch's order of the rollout's samples, or with a recurrent actor of its
    /// sequences (`seq_len` consecutive steps of one env; sequence `q` is env
    /// `q % n_envs`'s `q / n_envs`-th).
    indices: Vec<usize>,
    /// The current minibatch's samples (recurrent actor: its sequences' steps in order).
    samples: Vec<usize>,
    /// With the mirror term: every rollout state's reflection, normalised like the
    /// rollout (the statistics do not change during an update, so once per update).
    reflected: Vec<f32>,
    /// With the anchor term: the anchors normalised like the rollout (once per update).
    anchor_obs: Vec<f32>,
}

impl UpdateScratch {
    pub fn new(model: &ActorCritic, cfg: &PpoConfig) -> Self {
        UpdateScratch {
            grad_ws: GradWorkspace::new(model, cfg.batch_size),
            mb: Minibatch::default(),
            indices: (0..cfg.rollout_size() / seq_len(cfg)).collect(),
            samples: Vec::new(),
            reflected: Vec::new(),
            anchor_obs: Vec::new(),
        }
    }

    /// A fresh permutation of `0..N` (`np.random.permutation`), so the previous epoch's
    /// order is not hidden state.
    fn shuffle(&mut self, rng: &mut ChaCha8Rng) {
        for (k, i) in self.indices.iter_mut().enumerate() {
            *i = k;
        }
        self.indices.shuffle(rng);
    }
}

impl Trainer {
    /// SB3 `train`: `n_epochs` passes of shuffled minibatches.
    pub(super) fn train_epochs(&mut self, log: &mut UpdateLog) -> Result<(), PpoError> {
        let lr = self.current_lr();
        let coefs = self.loss_coefs();
        let (mut sums, mut count) = (MbStats::default(), 0usize);
        let mut last_loss = 0.0;
        if let (true, Some(m)) = (self.cfg.mirror_coef > 0.0, self.venv.mirror()) {
            let rms = self.cfg.normalize_obs.then_some(&self.obs_rms);
            let (clip, eps) = (self.cfg.clip_obs, self.cfg.norm_epsilon);
            reflect_rows(&self.buf.obs, self.venv.obs_dim(), m, rms, clip, eps, &mut self.batch.reflected);
        }
        if self.cfg.anchor_coef > 0.0 {
            let od = self.venv.obs_dim();
            let out = &mut self.batch.anchor_obs;
            out.resize(self.anchors.obs.len(), 0.0);
            for (raw, row) in self.anchors.obs.chunks_exact(od).zip(out.chunks_exact_mut(od)) {
                super::normalize_row(&self.cfg, &self.obs_rms, raw, row);
            }
        }
        // Units of the shuffled order: samples, or a recurrent actor's whole sequences.
        let per_minibatch = self.cfg.batch_size / seq_len(&self.cfg);
        'epochs: for _epoch in 0..self.cfg.n_epochs {
            self.batch.shuffle(&mut self.rng);
            for chunk_start in (0..self.batch.indices.len()).step_by(per_minibatch) {
                let end = (chunk_start + per_minibatch).min(self.batch.indices.len());
                let turn = self.progress.n_updates as usize * self.cfg.minibatches_per_epoch()
                    + chunk_start / per_minibatch;
                self.fill_minibatch(chunk_start..end, coefs.bc > 0.0, turn);
                let b = &mut self.batch;
                let s = minibatch_gradient(
                    &self.model,
                    &self.params,
                    &b.mb,
                    coefs,
                    &mut b.grad_ws,
                    &mut self.grads,
                );
                if !s.loss.is_finite() {
                    let at = self.progress.iteration;
                    return Err(PpoError::Diverged(format!("non-finite loss at update {at}")));
                }
                sums.accumulate(&s);
                count += 1;
                if self.cfg.target_kl.is_some_and(|tk| s.approx_kl > 1.5 * tk) {
                    // The stopped epoch counts, as in SB3.
                    self.progress.n_updates += 1;
                    break 'epochs;
                }
                last_loss = s.loss;
                clip_grad_norm(&mut self.grads, self.cfg.max_grad_norm as f32);
                self.adam.step(&mut self.params, &self.grads, lr as f32);
            }
            self.progress.n_updates += 1;
        }
        self.log_update(log, lr, coefs.bc, &sums, count, last_loss);
        Ok(())
    }

    /// The samples `range` of the epoch's order as the minibatch, advantages normalised
    /// when `normalize_advantage`; with the anchor term, the `turn`-th block of
    /// [`ANCHORS_PER_MINIBATCH`] anchors (all of them when there are no more), so every
    /// anchor is read in turn and a resumed run reads the same ones.
    fn fill_minibatch(&mut self, range: std::ops::Range<usize>, imitate: bool, turn: usize) {
        let (od, ad, pd) = (self.venv.obs_dim(), self.venv.act_dim(), self.extra.dim);
        let b = &mut self.batch;
        b.samples.clear();
        match self.cfg.recurrent {
            Some(r) => {
                let n = self.cfg.n_envs;
                for &q in &b.indices[range.clone()] {
                    let (env, first) = (q % n, (q / n) * r.seq_len);
                    b.samples.extend((first..first + r.seq_len).map(|step| step * n + env));
                }
            }
            None => b.samples.extend_from_slice(&b.indices[range.clone()]),
        }
        b.mb.gather(&self.buf, &b.samples, od, ad, pd, imitate);
        if let Some(r) = self.cfg.recurrent {
            b.mb.gather_sequences(&self.buf, &b.samples, r.seq_len, r.hidden);
        }
        let mirror = self.venv.mirror().filter(|_| self.cfg.mirror_coef > 0.0);
        let anchors = self.cfg.anchor_coef > 0.0;
        if mirror.is_some() || anchors {
            // The actor's input: the states, then their reflections in the same order,
            // then the anchors.
            b.mb.actor_obs.clear();
            b.mb.actor_obs.extend_from_slice(&b.mb.obs);
            if let Some(m) = mirror {
                for &i in &b.samples {
                    b.mb.actor_obs.extend_from_slice(&b.reflected[i * od..(i + 1) * od]);
                }
                b.mb.act_sign.clone_from(&m.act_sign);
            }
            if anchors {
                let k = self.anchors.actions.len() / ad;
                let n = k.min(ANCHORS_PER_MINIBATCH);
                b.mb.anchor_actions.clear();
                for i in (0..n).map(|i| (turn * n + i) % k) {
                    b.mb.actor_obs.extend_from_slice(&b.anchor_obs[i * od..(i + 1) * od]);
                    b.mb.anchor_actions.extend_from_slice(&self.anchors.actions[i * ad..(i + 1) * ad]);
                }
            }
        }
        if self.cfg.normalize_advantage {
            normalize_advantages(&mut b.mb.advantages);
        }
    }

    /// The update's statistics: means over its `count` minibatches of `sums`, the last
    /// minibatch's total loss, and the rollout's explained variance and policy std.
    fn log_update(
        &self,
        log: &mut UpdateLog,
        lr: f64,
        bc: f32,
        sums: &MbStats,
        count: usize,
        last_loss: f64,
    ) {
        let c = count.max(1) as f64;
        log.policy_gradient_loss = sums.pg_loss / c;
        log.value_loss = sums.value_loss / c;
        log.entropy_loss = sums.entropy_loss / c;
        log.clip_fraction = sums.clip_fraction / c;
        log.approx_kl = sums.approx_kl / c;
        log.loss = last_loss;
        log.bc_loss = (bc > 0.0).then(|| sums.bc_loss / c);
        log.learning_rate = lr;
        log.n_updates = self.progress.n_updates;
        log.explained_variance = explained_variance(&self.buf.values, &self.buf.returns);
        let ls = self.model.split(&self.params).1;
        log.std = ls.iter().map(|v| (*v as f64).exp()).sum::<f64>() / ls.len() as f64;
    }

    /// The loss coefficients of this update (the imitation weight on its schedule).
    fn loss_coefs(&self) -> LossCoefs {
        let bc = self.current_bc();
        LossCoefs {
            clip: self.cfg.clip_range as f32,
            clip_vf: self.cfg.clip_range_vf.map(|v| v as f32),
            ent_coef: self.cfg.ent_coef as f32,
            vf_coef: self.cfg.vf_coef as f32,
            bc: bc as f32,
            mirror: self.cfg.mirror_coef as f32,
            anchor: self.cfg.anchor_coef as f32,
            bc_nll: self.cfg.bc_objective == BcObjective::Nll,
            ppo_w: if self.cfg.bc_handover && self.cfg.bc_coef > 0.0 {
                (1.0 - bc / self.cfg.bc_coef) as f32
            } else {
                1.0
            },
        }
    }

    /// The learning rate now: constant, or falling linearly to 0 at `total_timesteps`
    /// (SB3 `progress_remaining`).
    fn current_lr(&self) -> f64 {
        match self.cfg.lr_schedule {
            LrSchedule::Constant => self.cfg.learning_rate,
            LrSchedule::Linear => {
                let total = self.progress.total_timesteps.max(1) as f64;
                self.cfg.learning_rate * (1.0 - self.progress.num_timesteps as f64 / total).max(0.0)
            }
        }
    }

    /// Weight of the imitation term now: `bc_coef` falling linearly to 0 at
    /// `bc_anneal_frac * total_timesteps`.
    fn current_bc(&self) -> f64 {
        if self.cfg.bc_coef == 0.0 {
            return 0.0;
        }
        let horizon = (self.cfg.bc_anneal_frac * self.progress.total_timesteps.max(1) as f64).max(1.0);
        self.cfg.bc_coef * (1.0 - self.progress.num_timesteps as f64 / horizon).max(0.0)
    }
}

/// Steps per unit of the shuffled order: a recurrent actor's sequence length, else 1.
fn seq_len(cfg: &PpoConfig) -> usize {
    cfg.recurrent.map_or(1, |r| r.seq_len)
}

/// Each row of `obs` (rows of `od`, normalised by `rms` when given) reflected under `m`,
/// into `out`. The reflection acts on raw observations, so a normalised row is
/// un-normalised with the current statistics, reflected and normalised again (clipped to
/// `clip`); without normalisation it is reflected as it is.
fn reflect_rows(
    obs: &[f32],
    od: usize,
    m: &crate::env::Mirror,
    rms: Option<&crate::normalize::RunningMeanStd>,
    clip: f64,
    eps: f64,
    out: &mut Vec<f32>,
) {
    out.clear();
    // The statistics' scales once per component, not once per row.
    let scale: Vec<f64> = rms.map(|r| r.var.iter().map(|v| (v + eps).sqrt()).collect()).unwrap_or_default();
    for row in obs.chunks_exact(od) {
        for i in 0..od {
            let k = m.obs_source[i];
            let v = match rms {
                Some(r) => {
                    let raw = row[k] as f64 * scale[k] + r.mean[k];
                    ((m.obs_sign[i] as f64 * raw - r.mean[i]) / scale[i]).clamp(-clip, clip) as f32
                }
                None => m.obs_sign[i] * row[k],
            };
            out.push(v);
        }
    }
}
