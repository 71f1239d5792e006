//! SB3 `collect_rollouts`: the rollout storage, the per-step scratch, and the steps that
//! fill them.

use rand_distr::{Distribution, StandardNormal};

use crate::config::PpoConfig;
use crate::env::Step;
use crate::gae::compute_gae;
use crate::loss::gaussian_log_prob_of_noise;
use crate::mlp::MlpWorkspace;
use crate::model::{ActorCritic, ActorWorkspace};
use crate::vec_env::EpisodeInfo;

use super::{normalize_row, Trainer};

/// Rollout storage, step-major (`index = step * n_envs + env`).
#[derive(Debug, Clone)]
pub(super) struct RolloutBuffer {
    /// Normalised observations (`obs_dim` per sample).
    pub obs: Vec<f32>,
    /// Sampled actions, unclipped (`act_dim` per sample).
    pub actions: Vec<f32>,
    /// Normalised rewards, with the bootstrap of truncated episodes.
    pub rewards: Vec<f32>,
    /// The critic's values.
    pub values: Vec<f32>,
    /// Log-probabilities of the actions under the policy that sampled them.
    pub log_probs: Vec<f32>,
    /// The sample's observation is the first of an episode.
    pub episode_starts: Vec<bool>,
    /// GAE advantages and TD(lambda) returns.
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
    /// Teacher actions and whether each sample has one (only while imitating).
    pub teacher: Vec<f32>,
    pub teacher_w: Vec<f32>,
    /// Normalised privileged critic features (asymmetric critic only).
    pub critic_extra: Vec<f32>,
    /// The recurrent actor's state before each sample's step (zeros at an episode's
    /// start; `hidden` per sample, empty without one): where a training sequence that
    /// begins at the sample starts.
    pub hidden_in: Vec<f32>,
}

impl RolloutBuffer {
    /// Storage for one rollout of `cfg` with these sizes (observation, action,
    /// privileged features).
    pub fn new(cfg: &PpoConfig, od: usize, ad: usize, pd: usize, hidden: usize) -> Self {
        let size = cfg.rollout_size();
        let imitate = cfg.bc_coef > 0.0;
        RolloutBuffer {
            obs: vec![0.0; size * od],
            actions: vec![0.0; size * ad],
            rewards: vec![0.0; size],
            values: vec![0.0; size],
            log_probs: vec![0.0; size],
            episode_starts: vec![false; size],
            advantages: vec![0.0; size],
            returns: vec![0.0; size],
            teacher: vec![0.0; if imitate { size * ad } else { 0 }],
            teacher_w: vec![0.0; if imitate { size } else { 0 }],
            critic_extra: vec![0.0; size * pd],
            hidden_in: vec![0.0; size * hidden],
        }
    }
}

/// What one vectorised step needs besides the buffer (one row per env), allocated once.
#[derive(Debug, Clone)]
pub(super) struct RolloutScratch {
    /// Raw observations after the step (reset ones where an episode ended), and the
    /// terminal observations of the episodes that ended.
    pub raw_obs: Vec<f32>,
    pub terminal_obs: Vec<f32>,
    /// `raw_obs` normalised.
    pub norm_obs: Vec<f32>,
    /// f64 copy of `raw_obs` for the statistics.
    pub f64_tmp: Vec<f64>,
    pub steps: Vec<Step>,
    pub finished: Vec<Option<EpisodeInfo>>,
    pub has_label: Vec<bool>,
    /// Actions clipped to the bounds, as the envs receive them.
    pub clipped_actions: Vec<f32>,
    /// One env's standard normal draws (`act_dim`).
    pub noise: Vec<f32>,
    pub raw_rewards: Vec<f32>,
    pub dones: Vec<bool>,
    pub norm_rewards: Vec<f32>,
    /// One terminal state's critic input `[obs | privileged features]`.
    pub one_obs: Vec<f32>,
    /// Actor and critic over every env's state, and the critic over one state.
    pub actor: ActorWorkspace,
    pub critic: MlpWorkspace,
    pub one_critic: MlpWorkspace,
}

impl RolloutScratch {
    /// Scratch for `n` envs of `model`'s sizes.
    pub fn new(model: &ActorCritic, n: usize) -> Self {
        let (od, ad) = (model.obs_dim(), model.act_dim());
        RolloutScratch {
            raw_obs: vec![0.0; n * od],
            terminal_obs: vec![0.0; n * od],
            norm_obs: vec![0.0; n * od],
            f64_tmp: vec![0.0; n * od],
            steps: vec![Step { reward: 0.0, terminated: false, truncated: false, success: None }; n],
            finished: vec![None; n],
            has_label: vec![false; n],
            clipped_actions: vec![0.0; n * ad],
            noise: vec![0.0; ad],
            raw_rewards: vec![0.0; n],
            dones: vec![false; n],
            norm_rewards: vec![0.0; n],
            one_obs: vec![0.0; model.critic.input_dim()],
            actor: model.actor_workspace(n),
            critic: model.critic.workspace(n),
            one_critic: model.critic.workspace(1),
        }
    }
}

impl Trainer {
    /// SB3 `collect_rollouts`: `n_steps` steps of every env into the buffer, then GAE.
    pub(super) fn collect_rollout(&mut self) {
        let n = self.cfg.n_envs;
        for step in 0..self.cfg.n_steps {
            let base = step * n;
            self.act(base);
            self.record_state(base);
            self.step_envs();
            self.observe();
            self.extra.observe(&self.venv, &self.cfg);
            self.normalize_rewards();
            self.bootstrap_truncated();
            self.buf.rewards[base..base + n].copy_from_slice(&self.scratch.norm_rewards);
            self.last_obs.copy_from_slice(&self.scratch.norm_obs);
            self.last_episode_starts.copy_from_slice(&self.scratch.dones);
        }
        self.rollout_values();
        compute_gae(
            &self.buf.rewards,
            &self.buf.values,
            &self.buf.episode_starts,
            self.scratch.critic.output(),
            &self.last_episode_starts,
            n,
            self.cfg.gamma as f32,
            self.cfg.gae_lambda as f32,
            &mut self.buf.advantages,
            &mut self.buf.returns,
        );
    }

    /// Samples every env's action at its last state (a recurrent actor's state restarting
    /// from zeros where an episode starts), `mu + exp(log_std) * z` with `z`
    /// from the env's own stream, into the buffer at `base` with its log-probability and
    /// the critic's value; the clipped actions go to the scratch.
    fn act(&mut self, base: usize) {
        let n = self.cfg.n_envs;
        let ad = self.venv.act_dim();
        let nh = self.model.hidden_dim();
        if nh > 0 {
            for (h, &start) in self.hidden.chunks_exact_mut(nh).zip(&self.last_episode_starts) {
                if start {
                    h.fill(0.0);
                }
            }
            self.buf.hidden_in[base * nh..(base + n) * nh].copy_from_slice(&self.hidden);
        }
        self.model.actor_step(
            self.model.split(&self.params).0,
            &self.last_obs,
            n,
            &mut self.hidden,
            &mut self.scratch.actor,
        );
        self.rollout_values();
        let log_std = self.model.split(&self.params).1;
        let s = &mut self.scratch;
        for e in 0..n {
            #[allow(clippy::needless_range_loop)]
            for j in 0..ad {
                let mu = s.actor.output()[e * ad + j];
                let z: f32 = StandardNormal.sample(self.venv.rng_mut(e));
                let act = mu + log_std[j].exp() * z;
                s.noise[j] = z;
                self.buf.actions[(base + e) * ad + j] = act;
                s.clipped_actions[e * ad + j] = act.clamp(self.venv.low()[j], self.venv.high()[j]);
            }
            self.buf.log_probs[base + e] = gaussian_log_prob_of_noise(&s.noise, log_std);
            self.buf.values[base + e] = s.critic.output()[e];
        }
    }

    /// Stores every env's last state at `base`: observation, privileged features, the
    /// teacher's labels (while imitating) and episode starts.
    fn record_state(&mut self, base: usize) {
        let n = self.cfg.n_envs;
        let (od, ad, pd) = (self.venv.obs_dim(), self.venv.act_dim(), self.extra.dim);
        self.buf.obs[base * od..(base + n) * od].copy_from_slice(&self.last_obs);
        self.buf.critic_extra[base * pd..(base + n) * pd].copy_from_slice(&self.extra.last);
        if self.cfg.bc_coef > 0.0 {
            let has_label = &mut self.scratch.has_label;
            self.venv.labels(&mut self.buf.teacher[base * ad..(base + n) * ad], has_label);
            for (w, &h) in self.buf.teacher_w[base..base + n].iter_mut().zip(has_label.iter()) {
                *w = if h { 1.0 } else { 0.0 };
            }
        }
        self.buf.episode_starts[base..base + n].copy_from_slice(&self.last_episode_starts);
    }

    /// Steps every env with the clipped actions (auto-reset), counts the steps and keeps
    /// the finished episodes' statistics.
    fn step_envs(&mut self) {
        let s = &mut self.scratch;
        self.venv.step(
            &s.clipped_actions,
            &mut s.raw_obs,
            &mut s.terminal_obs,
            &mut s.steps,
            &mut s.finished,
        );
        self.progress.num_timesteps += self.cfg.n_envs as u64;
        for e in 0..self.cfg.n_envs {
            s.raw_rewards[e] = s.steps[e].reward;
            s.dones[e] = s.steps[e].done();
            if let Some(info) = s.finished[e] {
                self.bookkeeping.record_episode(info);
            }
        }
    }

    /// The step's rewards as stored: normalised by the running return statistics (when
    /// `normalize_reward`), into `scratch.norm_rewards`.
    fn normalize_rewards(&mut self) {
        let s = &mut self.scratch;
        if self.cfg.normalize_reward {
            self.rew_norm.step(
                &s.raw_rewards,
                &s.dones,
                self.cfg.gamma,
                self.cfg.clip_reward,
                self.cfg.norm_epsilon,
                &mut s.norm_rewards,
            );
        } else {
            s.norm_rewards.copy_from_slice(&s.raw_rewards);
        }
    }

    /// Bootstrap on truncation: `r += gamma * V(normalised terminal state)`.
    fn bootstrap_truncated(&mut self) {
        let od = self.venv.obs_dim();
        let gamma = self.cfg.gamma as f32;
        let s = &mut self.scratch;
        for e in 0..self.cfg.n_envs {
            let step = s.steps[e];
            if step.truncated && !step.terminated {
                normalize_row(
                    &self.cfg,
                    &self.obs_rms,
                    &s.terminal_obs[e * od..(e + 1) * od],
                    &mut s.one_obs[..od],
                );
                self.extra.terminal_of(e, &self.cfg, &mut s.one_obs[od..]);
                self.model.critic.forward(self.model.split(&self.params).2, &s.one_obs, 1, &mut s.one_critic);
                s.norm_rewards[e] += gamma * s.one_critic.output()[0];
            }
        }
    }

    /// The critic's values of every env's last state, into `scratch.critic`.
    fn rollout_values(&mut self) {
        let input = self.extra.critic_input(&self.last_obs, self.venv.obs_dim());
        let n = self.cfg.n_envs;
        self.model.critic.forward(self.model.split(&self.params).2, input, n, &mut self.scratch.critic);
    }
}
