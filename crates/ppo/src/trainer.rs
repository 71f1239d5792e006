//! The PPO trainer (SB3 `PPO.learn`: `collect_rollouts` then `train`, repeated).

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::checkpoint::{self, CheckpointMeta, TrainingState};
use crate::config::{BcObjective, LrSchedule, PpoConfig};
use crate::env::{Env, EnvFactory, Step};
use crate::error::{CheckpointError, PpoError};
use crate::gae::compute_gae;
use crate::log::{CsvLog, COLUMNS};
use crate::loss::{
    clipped_surrogate, clipped_value, explained_variance, gaussian_entropy, gaussian_log_prob,
    gaussian_log_prob_of_noise, normalize_advantages, HALF_LN_2PI,
};
use crate::mlp::MlpWorkspace;
use crate::model::ActorCritic;
use crate::normalize::{normalize_obs, RewardNormalizer, RunningMeanStd};
use crate::optim::{clip_grad_norm, Adam};
use crate::vec_env::{EnvParallelism, EpisodeInfo, RngState, VecEnv};

/// Options of a training run that are not PPO hyperparameters.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Total environment steps (SB3 `total_timesteps`; also the horizon of the linear
    /// learning-rate decay).
    pub total_timesteps: u64,
    /// Output directory for `progress.csv`, `checkpoints/` (none: no files).
    pub out_dir: Option<PathBuf>,
    /// Evaluate every this many env steps, checked after each update (0: never;
    /// default 10,000 as in the paper).
    pub eval_freq: u64,
    /// Episodes per evaluation (default 10).
    pub n_eval_episodes: usize,
    /// Periodic checkpoint every this many env steps (0: never; default 0).
    pub checkpoint_freq: u64,
    /// Show a progress bar (only drawn when stderr is a terminal; default true).
    pub progress: bool,
    /// Environment description stored in checkpoints (`env_meta`).
    pub env_meta: serde_json::Value,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            total_timesteps: 55_296,
            out_dir: None,
            eval_freq: 10_000,
            n_eval_episodes: 10,
            checkpoint_freq: 0,
            progress: true,
            env_meta: serde_json::Value::Null,
        }
    }
}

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

/// Result of [`Trainer::learn`].
#[derive(Debug, Clone, Default)]
pub struct TrainSummary {
    /// Every update's statistics.
    pub updates: Vec<UpdateLog>,
    /// Best evaluation mean reward.
    pub best_eval: Option<f64>,
    /// Environment steps done.
    pub total_timesteps: u64,
}

/// Loss coefficients for one minibatch.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LossCoefs {
    pub clip: f32,
    pub clip_vf: Option<f32>,
    pub ent_coef: f32,
    pub vf_coef: f32,
    /// Current weight of the imitation term (0: none).
    pub bc: f32,
    /// The imitation term is the teacher action's negative log-likelihood (else the
    /// squared gap of the mean).
    pub bc_nll: bool,
    /// Weight of the surrogate and entropy terms (1 except while handing over).
    pub ppo_w: f32,
}

/// Per-minibatch statistics.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct MbStats {
    pub pg_loss: f64,
    pub value_loss: f64,
    pub entropy_loss: f64,
    pub loss: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
    pub bc_loss: f64,
}

/// A minibatch, contiguous.
#[derive(Debug, Default, Clone)]
pub(crate) struct Minibatch {
    pub obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub old_log_prob: Vec<f32>,
    pub old_values: Vec<f32>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
    /// Teacher actions (`act_dim` per sample) and their weights (1 labelled, 0 not);
    /// filled only while imitating.
    pub teacher: Vec<f32>,
    pub teacher_w: Vec<f32>,
    /// The critic's input rows `[obs | privileged features]` (asymmetric critic only;
    /// empty: the critic reads `obs`).
    pub critic_obs: Vec<f32>,
}

impl Minibatch {
    /// What the critic reads.
    fn critic_input(&self) -> &[f32] {
        if self.critic_obs.is_empty() {
            &self.obs
        } else {
            &self.critic_obs
        }
    }
}

/// Rows `[obs_i | extra_i]` of the asymmetric critic's input, into `out`.
fn critic_rows(obs: &[f32], extra: &[f32], od: usize, pd: usize, out: &mut Vec<f32>) {
    out.clear();
    for (o, e) in obs.chunks_exact(od).zip(extra.chunks_exact(pd)) {
        out.extend_from_slice(o);
        out.extend_from_slice(e);
    }
}

/// Scratch for gradient computation.
#[derive(Debug, Clone)]
pub(crate) struct GradWorkspace {
    pub actor: MlpWorkspace,
    pub critic: MlpWorkspace,
}

impl GradWorkspace {
    pub fn new(model: &ActorCritic, batch: usize) -> Self {
        GradWorkspace { actor: model.actor.workspace(batch), critic: model.critic.workspace(batch) }
    }
}

/// Loss and full gradient of one minibatch (actor and critic on two rayon tasks; each
/// computes the same thing whatever the thread count). `grads` is overwritten.
pub(crate) fn minibatch_gradient(
    model: &ActorCritic,
    params: &[f32],
    mb: &Minibatch,
    c: LossCoefs,
    ws: &mut GradWorkspace,
    grads: &mut [f32],
) -> MbStats {
    let b = mb.returns.len();
    let a = model.act_dim();
    let (pa, pls, pc) = model.split(params);
    let (ga, gls, gc) = model.split_mut(grads);
    let GradWorkspace { actor: wa, critic: wc } = ws;
    let actor_task = || {
        model.actor.forward(pa, &mb.obs, b, wa);
        let inv_var: [f32; 16] = {
            let mut t = [0.0f32; 16];
            for (j, ls) in pls.iter().enumerate().take(16) {
                t[j] = (-2.0 * ls).exp();
            }
            t
        };
        gls.fill(0.0);
        let (mut pg_sum, mut kl, mut clipped) = (0.0f64, 0.0f64, 0usize);
        let inv_b = 1.0 / b as f32;
        // Gradient w.r.t. the mean is written in place of the output (after reading it).
        let out_len = b * a;
        for i in 0..b {
            let row = i * a..(i + 1) * a;
            let logp = gaussian_log_prob(&mb.actions[row.clone()], &wa.output()[row], pls);
            let log_ratio = logp - mb.old_log_prob[i];
            let ratio = log_ratio.exp();
            let (surr, dsurr) = clipped_surrogate(ratio, mb.advantages[i], c.clip);
            pg_sum += surr as f64;
            kl += ((ratio - 1.0) - log_ratio) as f64;
            if (ratio - 1.0).abs() > c.clip {
                clipped += 1;
            }
            let dlogp = -inv_b * dsurr * ratio * c.ppo_w;
            for j in 0..a {
                let mu = wa.output()[i * a + j];
                let d = mb.actions[i * a + j] - mu;
                let iv = if a <= 16 { inv_var[j] } else { (-2.0 * pls[j]).exp() };
                gls[j] += dlogp * (d * d * iv - 1.0);
                wa.output_grad_mut()[i * a + j] = dlogp * d * iv;
            }
        }
        debug_assert_eq!(out_len, wa.output_grad_mut().len());
        let mut bc_sum = 0.0f64;
        if c.bc > 0.0 {
            // Gradients of bc * mean_i w_i l_i, added to the surrogate's: l = |mu - a*|^2
            // (mean only), or l = -log N(a*; mu, sigma) (mean and log sigma).
            for i in 0..b {
                let w = mb.teacher_w[i];
                if w == 0.0 {
                    continue;
                }
                for j in 0..a {
                    let d = wa.output()[i * a + j] - mb.teacher[i * a + j];
                    let k = c.bc * w * inv_b;
                    if c.bc_nll {
                        let iv = if a <= 16 { inv_var[j] } else { (-2.0 * pls[j]).exp() };
                        bc_sum += (w * (0.5 * d * d * iv + pls[j] + HALF_LN_2PI)) as f64;
                        wa.output_grad_mut()[i * a + j] += k * d * iv;
                        gls[j] += k * (1.0 - d * d * iv);
                    } else {
                        bc_sum += (w * d * d) as f64;
                        wa.output_grad_mut()[i * a + j] += k * 2.0 * d;
                    }
                }
            }
        }
        let entropy = gaussian_entropy(pls);
        for g in gls.iter_mut() {
            *g -= c.ent_coef * c.ppo_w;
        }
        model.actor.backward(pa, &mb.obs, wa, ga);
        (-pg_sum / b as f64, -(entropy as f64), kl / b as f64, clipped as f64 / b as f64, bc_sum / b as f64)
    };
    let critic_task = || {
        model.critic.forward(pc, mb.critic_input(), b, wc);
        let mut vl = 0.0f64;
        for i in 0..b {
            let v = wc.output()[i];
            let (vp, dvp) = clipped_value(v, mb.old_values[i], c.clip_vf);
            let e = vp - mb.returns[i];
            vl += (e as f64) * (e as f64);
            wc.output_grad_mut()[i] = c.vf_coef * 2.0 * e / b as f32 * dvp;
        }
        model.critic.backward(pc, mb.critic_input(), wc, gc);
        vl / b as f64
    };
    let ((pg_loss, entropy_loss, approx_kl, clip_fraction, bc_loss), value_loss) =
        rayon::join(actor_task, critic_task);
    MbStats {
        pg_loss,
        value_loss,
        entropy_loss,
        loss: c.ppo_w as f64 * (pg_loss + c.ent_coef as f64 * entropy_loss)
            + c.vf_coef as f64 * value_loss
            + c.bc as f64 * bc_loss,
        approx_kl,
        clip_fraction,
        bc_loss,
    }
}

/// Rollout storage, step-major (`index = step * n_envs + env`).
#[derive(Debug, Clone)]
struct RolloutBuffer {
    obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    values: Vec<f32>,
    log_probs: Vec<f32>,
    episode_starts: Vec<bool>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    /// Teacher actions and whether each sample has one (only while imitating).
    teacher: Vec<f32>,
    teacher_w: Vec<f32>,
    /// Normalised privileged critic features (asymmetric critic only).
    critic_extra: Vec<f32>,
}

/// The asymmetric critic's privileged features: statistics, the normalised features of
/// each env's last state, and scratch (all empty when the env has none).
#[derive(Debug, Clone)]
struct CriticExtra {
    dim: usize,
    rms: RunningMeanStd,
    last: Vec<f32>,
    raw: Vec<f32>,
    terminal: Vec<f32>,
    f64_tmp: Vec<f64>,
    /// `[obs | extra]` rows for the critic during rollouts.
    rows: Vec<f32>,
}

impl CriticExtra {
    fn new(dim: usize, n_envs: usize) -> Self {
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
    fn observe(&mut self, venv: &VecEnv, cfg: &PpoConfig) {
        if self.dim == 0 {
            return;
        }
        venv.critic_extras(&mut self.raw, &mut self.terminal);
        if cfg.normalize_obs {
            for (d, s) in self.f64_tmp.iter_mut().zip(&self.raw) {
                *d = *s as f64;
            }
            self.rms.update(&self.f64_tmp);
            for (o, r) in self.last.chunks_exact_mut(self.dim).zip(self.raw.chunks_exact(self.dim)) {
                normalize_obs(&self.rms, r, cfg.clip_obs, cfg.norm_epsilon, o);
            }
        } else {
            self.last.copy_from_slice(&self.raw);
        }
    }
    /// The normalised terminal features of env `e`, into `out`.
    fn terminal_of(&self, e: usize, cfg: &PpoConfig, out: &mut [f32]) {
        let r = &self.terminal[e * self.dim..(e + 1) * self.dim];
        if cfg.normalize_obs {
            normalize_obs(&self.rms, r, cfg.clip_obs, cfg.norm_epsilon, out);
        } else {
            out.copy_from_slice(r);
        }
    }
}

/// PPO trainer over `cfg.n_envs` parallel environments.
pub struct Trainer {
    cfg: PpoConfig,
    model: ActorCritic,
    params: Vec<f32>,
    grads: Vec<f32>,
    adam: Adam,
    venv: VecEnv,
    eval_env: Option<Box<dyn Env>>,
    obs_rms: RunningMeanStd,
    rew_norm: RewardNormalizer,
    rng: ChaCha8Rng,
    seed: u64,
    buf: RolloutBuffer,
    last_obs: Vec<f32>,
    last_episode_starts: Vec<bool>,
    num_timesteps: u64,
    n_updates: u64,
    iteration: u64,
    ep_info: VecDeque<(f64, u64)>,
    total_timesteps: u64,
    next_eval: u64,
    next_checkpoint: u64,
    best_eval: Option<f64>,
    // scratch (allocated once)
    raw_obs: Vec<f32>,
    terminal_obs: Vec<f32>,
    norm_tmp: Vec<f32>,
    steps: Vec<Step>,
    finished: Vec<Option<EpisodeInfo>>,
    has_label: Vec<bool>,
    clipped_actions: Vec<f32>,
    noise: Vec<f32>,
    raw_rewards: Vec<f32>,
    dones: Vec<bool>,
    norm_rewards: Vec<f32>,
    f64_tmp: Vec<f64>,
    roll_actor: MlpWorkspace,
    roll_critic: MlpWorkspace,
    one_critic: MlpWorkspace,
    one_actor: MlpWorkspace,
    grad_ws: GradWorkspace,
    mb: Minibatch,
    indices: Vec<usize>,
    extra: CriticExtra,
}

impl Trainer {
    /// Builds the trainer: `make_env(i)` creates training env `i`; `make_eval_env(0)`
    /// (optional) the evaluation env; `seed` drives everything random (init, action
    /// noise, env reset seeds, minibatch shuffling).
    pub fn new(
        cfg: PpoConfig,
        make_env: Box<EnvFactory>,
        make_eval_env: Option<Box<EnvFactory>>,
        seed: u64,
    ) -> Result<Trainer, PpoError> {
        cfg.validate()?;
        let venv = VecEnv::new(&*make_env, cfg.n_envs, seed)?;
        let (od, ad) = (venv.obs_dim(), venv.act_dim());
        let eval_env = make_eval_env.map(|f| f(0));
        if let Some(e) = &eval_env {
            if e.obs_dim() != od || e.act_dim() != ad {
                return Err(PpoError::Env("eval env sizes differ from the training env".into()));
            }
        }
        let model = ActorCritic::asymmetric(od, ad, venv.extra_dim(), &cfg);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let params = model.init_params(&cfg, &mut rng);
        let n = cfg.n_envs;
        let size = cfg.rollout_size();
        let np = model.param_count();
        let mut t = Trainer {
            grads: vec![0.0; np],
            adam: Adam::new(np, cfg.adam_beta1 as f32, cfg.adam_beta2 as f32, cfg.adam_eps as f32),
            obs_rms: RunningMeanStd::new(od),
            rew_norm: RewardNormalizer::new(n),
            buf: RolloutBuffer {
                obs: vec![0.0; size * od],
                actions: vec![0.0; size * ad],
                rewards: vec![0.0; size],
                values: vec![0.0; size],
                log_probs: vec![0.0; size],
                episode_starts: vec![false; size],
                advantages: vec![0.0; size],
                returns: vec![0.0; size],
                teacher: vec![0.0; if cfg.bc_coef > 0.0 { size * ad } else { 0 }],
                teacher_w: vec![0.0; if cfg.bc_coef > 0.0 { size } else { 0 }],
                critic_extra: vec![0.0; size * venv.extra_dim()],
            },
            extra: CriticExtra::new(venv.extra_dim(), n),
            last_obs: vec![0.0; n * od],
            last_episode_starts: vec![true; n],
            num_timesteps: 0,
            n_updates: 0,
            iteration: 0,
            ep_info: VecDeque::with_capacity(100),
            total_timesteps: 0,
            next_eval: 0,
            next_checkpoint: 0,
            best_eval: None,
            raw_obs: vec![0.0; n * od],
            terminal_obs: vec![0.0; n * od],
            norm_tmp: vec![0.0; n * od],
            steps: vec![Step { reward: 0.0, terminated: false, truncated: false, success: None }; n],
            finished: vec![None; n],
            has_label: vec![false; n],
            clipped_actions: vec![0.0; n * ad],
            noise: vec![0.0; ad],
            raw_rewards: vec![0.0; n],
            dones: vec![false; n],
            norm_rewards: vec![0.0; n],
            f64_tmp: vec![0.0; n * od],
            roll_actor: model.actor.workspace(n),
            roll_critic: model.critic.workspace(n),
            one_critic: model.critic.workspace(1),
            one_actor: model.actor.workspace(1),
            grad_ws: GradWorkspace::new(&model, cfg.batch_size),
            mb: Minibatch::default(),
            indices: (0..size).collect(),
            model,
            params,
            venv,
            eval_env,
            rng,
            seed,
            cfg,
        };
        t.venv.set_labels(t.cfg.bc_coef > 0.0);
        // SB3 `_setup_learn`: reset, update obs statistics with the first observations.
        let mut raw = std::mem::take(&mut t.raw_obs);
        t.venv.reset_all(&mut raw);
        t.observe(&raw, false);
        t.last_obs.copy_from_slice(&t.norm_tmp);
        t.raw_obs = raw;
        t.extra.observe(&t.venv, &t.cfg);
        Ok(t)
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
        let st = meta.training.clone().ok_or_else(|| CheckpointError::Mismatch {
            field: "training".into(),
            message: "checkpoint holds no training state (cannot resume)".into(),
        })?;
        let mut t = Trainer::new(meta.config.clone(), make_env, make_eval_env, st.seed)?;
        if t.venv.extra_dim() != meta.critic_extra_dim {
            return Err(CheckpointError::Mismatch {
                field: "critic_extra_dim".into(),
                message: format!(
                    "checkpoint's critic sees {} privileged features, the env gives {}",
                    meta.critic_extra_dim,
                    t.venv.extra_dim()
                ),
            }
            .into());
        }
        if t.venv.obs_dim() != meta.obs_dim || t.venv.act_dim() != meta.act_dim {
            return Err(CheckpointError::Mismatch {
                field: "obs_dim".into(),
                message: format!(
                    "checkpoint has obs_dim {} act_dim {}, env has {} and {}",
                    meta.obs_dim,
                    meta.act_dim,
                    t.venv.obs_dim(),
                    t.venv.act_dim()
                ),
            }
            .into());
        }
        let bad =
            |m: String| PpoError::from(CheckpointError::Sidecar { path: dir.to_path_buf(), message: m });
        let (m, v) = loaded.adam.ok_or_else(|| bad("weights file misses the optimizer state".into()))?;
        t.params = loaded.params;
        t.adam.m = m;
        t.adam.v = v;
        t.adam.t = st.adam_t;
        t.obs_rms = meta.obs_rms.clone();
        if st.reward_norm.returns.len() != t.cfg.n_envs || st.last_obs.len() != t.last_obs.len() {
            return Err(bad("training state sizes do not match n_envs / obs_dim".into()));
        }
        t.rew_norm = st.reward_norm.clone();
        t.rng = st.rng.restore().map_err(bad)?;
        t.venv.load_state(&st.envs).map_err(bad)?;
        t.last_obs = st.last_obs.clone();
        t.last_episode_starts = st.last_episode_starts.clone();
        t.num_timesteps = st.num_timesteps;
        t.n_updates = st.n_updates;
        t.iteration = st.iteration;
        t.ep_info = st.ep_info.iter().copied().collect();
        t.total_timesteps = st.total_timesteps;
        t.next_eval = st.next_eval;
        t.next_checkpoint = st.next_checkpoint;
        t.best_eval = st.best_eval;
        if let Some(rms) = &meta.critic_extra_rms {
            if st.last_critic_extra.len() != t.extra.last.len() {
                return Err(bad(
                    "training state's last_critic_extra does not match n_envs * critic_extra_dim".into(),
                ));
            }
            t.extra.rms = rms.clone();
            t.extra.last = st.last_critic_extra.clone();
        }
        Ok((t, meta.env_meta))
    }

    /// The configuration.
    pub fn config(&self) -> &PpoConfig {
        &self.cfg
    }
    /// Network shapes.
    pub fn model(&self) -> &ActorCritic {
        &self.model
    }
    /// Current flat parameters `[actor | log_std | critic]`.
    pub fn params(&self) -> &[f32] {
        &self.params
    }
    /// The seed of the run (a resumed trainer keeps its checkpoint's).
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Environment steps done.
    pub fn num_timesteps(&self) -> u64 {
        self.num_timesteps
    }
    /// `total_timesteps` of the run this trainer belongs to (0 before `learn`).
    pub fn total_timesteps(&self) -> u64 {
        self.total_timesteps
    }
    /// Observation statistics.
    pub fn obs_rms(&self) -> &RunningMeanStd {
        &self.obs_rms
    }
    /// Step envs on the rayon pool (`true`) or serially (`false`) instead of the default
    /// automatic choice (parallel only for envs costing > 20 us per step); results are
    /// identical in every mode.
    pub fn set_parallel_envs(&mut self, parallel: bool) {
        self.venv.parallelism = if parallel { EnvParallelism::Always } else { EnvParallelism::Never };
    }

    /// Normalises `raw` (n_envs rows) into `norm_tmp`, updating the statistics first when
    /// `update` and `normalize_obs`.
    fn observe(&mut self, raw: &[f32], update_only_when_training: bool) {
        let _ = update_only_when_training;
        if self.cfg.normalize_obs {
            for (d, s) in self.f64_tmp.iter_mut().zip(raw) {
                *d = *s as f64;
            }
            self.obs_rms.update(&self.f64_tmp);
            let od = self.venv.obs_dim();
            for (o, r) in self.norm_tmp.chunks_exact_mut(od).zip(raw.chunks_exact(od)) {
                normalize_obs(&self.obs_rms, r, self.cfg.clip_obs, self.cfg.norm_epsilon, o);
            }
        } else {
            self.norm_tmp.copy_from_slice(raw);
        }
    }

    fn normalize_one(&self, raw: &[f32], out: &mut [f32]) {
        if self.cfg.normalize_obs {
            normalize_obs(&self.obs_rms, raw, self.cfg.clip_obs, self.cfg.norm_epsilon, out);
        } else {
            out.copy_from_slice(raw);
        }
    }

    /// SB3 `collect_rollouts`: `n_steps` steps of every env into the buffer, then GAE.
    fn collect_rollout(&mut self) {
        let n = self.cfg.n_envs;
        let (od, ad) = (self.venv.obs_dim(), self.venv.act_dim());
        let gamma = self.cfg.gamma as f32;
        let mut one_obs = vec![0.0f32; od + self.extra.dim];
        for step in 0..self.cfg.n_steps {
            let base = step * n;
            self.model.actor.forward(
                self.model.split(&self.params).0,
                &self.last_obs,
                n,
                &mut self.roll_actor,
            );
            self.rollout_values(n);
            let log_std = self.model.split(&self.params).1;
            for e in 0..n {
                #[allow(clippy::needless_range_loop)]
                for j in 0..ad {
                    let mu = self.roll_actor.output()[e * ad + j];
                    let z: f32 = StandardNormal.sample(self.venv.rng_mut(e));
                    let act = mu + log_std[j].exp() * z;
                    self.noise[j] = z;
                    self.buf.actions[(base + e) * ad + j] = act;
                    self.clipped_actions[e * ad + j] = act.clamp(self.venv.low()[j], self.venv.high()[j]);
                }
                self.buf.log_probs[base + e] = gaussian_log_prob_of_noise(&self.noise, log_std);
                self.buf.values[base + e] = self.roll_critic.output()[e];
            }
            self.buf.obs[base * od..(base + n) * od].copy_from_slice(&self.last_obs);
            let pd = self.extra.dim;
            self.buf.critic_extra[base * pd..(base + n) * pd].copy_from_slice(&self.extra.last);
            if self.cfg.bc_coef > 0.0 {
                self.venv.labels(&mut self.buf.teacher[base * ad..(base + n) * ad], &mut self.has_label);
                for (w, &h) in self.buf.teacher_w[base..base + n].iter_mut().zip(&self.has_label) {
                    *w = if h { 1.0 } else { 0.0 };
                }
            }
            self.buf.episode_starts[base..base + n].copy_from_slice(&self.last_episode_starts);
            self.venv.step(
                &self.clipped_actions,
                &mut self.raw_obs,
                &mut self.terminal_obs,
                &mut self.steps,
                &mut self.finished,
            );
            self.num_timesteps += n as u64;
            for e in 0..n {
                self.raw_rewards[e] = self.steps[e].reward;
                self.dones[e] = self.steps[e].done();
                if let Some(info) = self.finished[e] {
                    if self.ep_info.len() == 100 {
                        self.ep_info.pop_front();
                    }
                    self.ep_info.push_back((info.ret, info.len));
                }
            }
            let raw = std::mem::take(&mut self.raw_obs);
            self.observe(&raw, true);
            self.raw_obs = raw;
            self.extra.observe(&self.venv, &self.cfg);
            if self.cfg.normalize_reward {
                self.rew_norm.step(
                    &self.raw_rewards,
                    &self.dones,
                    self.cfg.gamma,
                    self.cfg.clip_reward,
                    self.cfg.norm_epsilon,
                    &mut self.norm_rewards,
                );
            } else {
                self.norm_rewards.copy_from_slice(&self.raw_rewards);
            }
            // Bootstrap on truncation: r += gamma * V(normalised terminal observation).
            for e in 0..n {
                let s = self.steps[e];
                if s.truncated && !s.terminated {
                    self.normalize_one(&self.terminal_obs[e * od..(e + 1) * od], &mut one_obs[..od]);
                    self.extra.terminal_of(e, &self.cfg, &mut one_obs[od..]);
                    self.model.critic.forward(
                        self.model.split(&self.params).2,
                        &one_obs,
                        1,
                        &mut self.one_critic,
                    );
                    self.norm_rewards[e] += gamma * self.one_critic.output()[0];
                }
            }
            self.buf.rewards[base..base + n].copy_from_slice(&self.norm_rewards);
            self.last_obs.copy_from_slice(&self.norm_tmp);
            self.last_episode_starts.copy_from_slice(&self.dones);
        }
        self.rollout_values(n);
        let last_values = self.roll_critic.output().to_vec();
        compute_gae(
            &self.buf.rewards,
            &self.buf.values,
            &self.buf.episode_starts,
            &last_values,
            &self.last_episode_starts,
            n,
            gamma,
            self.cfg.gae_lambda as f32,
            &mut self.buf.advantages,
            &mut self.buf.returns,
        );
    }

    /// The critic's values of every env's last state, into `roll_critic`.
    fn rollout_values(&mut self, n: usize) {
        let input = if self.extra.dim == 0 {
            &self.last_obs
        } else {
            critic_rows(
                &self.last_obs,
                &self.extra.last,
                self.venv.obs_dim(),
                self.extra.dim,
                &mut self.extra.rows,
            );
            &self.extra.rows
        };
        self.model.critic.forward(self.model.split(&self.params).2, input, n, &mut self.roll_critic);
    }

    fn current_lr(&self) -> f64 {
        match self.cfg.lr_schedule {
            LrSchedule::Constant => self.cfg.learning_rate,
            LrSchedule::Linear => {
                let total = self.total_timesteps.max(1) as f64;
                self.cfg.learning_rate * (1.0 - self.num_timesteps as f64 / total).max(0.0)
            }
        }
    }

    /// Weight of the imitation term now: `bc_coef` falling linearly to 0 at
    /// `bc_anneal_frac * total_timesteps`.
    fn current_bc(&self) -> f64 {
        if self.cfg.bc_coef == 0.0 {
            return 0.0;
        }
        let horizon = (self.cfg.bc_anneal_frac * self.total_timesteps.max(1) as f64).max(1.0);
        self.cfg.bc_coef * (1.0 - self.num_timesteps as f64 / horizon).max(0.0)
    }

    /// SB3 `train`: `n_epochs` passes of shuffled minibatches.
    fn train_epochs(&mut self, log: &mut UpdateLog) -> Result<(), PpoError> {
        let lr = self.current_lr();
        let (od, ad) = (self.venv.obs_dim(), self.venv.act_dim());
        let bc = self.current_bc();
        let coefs = LossCoefs {
            clip: self.cfg.clip_range as f32,
            clip_vf: self.cfg.clip_range_vf.map(|v| v as f32),
            ent_coef: self.cfg.ent_coef as f32,
            vf_coef: self.cfg.vf_coef as f32,
            bc: bc as f32,
            bc_nll: self.cfg.bc_objective == BcObjective::Nll,
            ppo_w: if self.cfg.bc_handover && self.cfg.bc_coef > 0.0 {
                (1.0 - bc / self.cfg.bc_coef) as f32
            } else {
                1.0
            },
        };
        let (mut sums, mut count) = (MbStats::default(), 0usize);
        let mut last_loss = 0.0;
        let mut continue_training = true;
        for _epoch in 0..self.cfg.n_epochs {
            // A fresh permutation of 0..N each epoch (np.random.permutation), so the
            // previous order is not hidden state.
            for (k, i) in self.indices.iter_mut().enumerate() {
                *i = k;
            }
            self.indices.shuffle(&mut self.rng);
            for chunk_start in (0..self.indices.len()).step_by(self.cfg.batch_size) {
                let end = (chunk_start + self.cfg.batch_size).min(self.indices.len());
                let mb = &mut self.mb;
                let bsz = end - chunk_start;
                mb.obs.resize(bsz * od, 0.0);
                mb.actions.resize(bsz * ad, 0.0);
                for v in [&mut mb.old_log_prob, &mut mb.old_values, &mut mb.advantages, &mut mb.returns] {
                    v.resize(bsz, 0.0);
                }
                for (k, &i) in self.indices[chunk_start..end].iter().enumerate() {
                    mb.obs[k * od..(k + 1) * od].copy_from_slice(&self.buf.obs[i * od..(i + 1) * od]);
                    mb.actions[k * ad..(k + 1) * ad].copy_from_slice(&self.buf.actions[i * ad..(i + 1) * ad]);
                    mb.old_log_prob[k] = self.buf.log_probs[i];
                    mb.old_values[k] = self.buf.values[i];
                    mb.advantages[k] = self.buf.advantages[i];
                    mb.returns[k] = self.buf.returns[i];
                }
                if coefs.bc > 0.0 {
                    mb.teacher.resize(bsz * ad, 0.0);
                    mb.teacher_w.resize(bsz, 0.0);
                    for (k, &i) in self.indices[chunk_start..end].iter().enumerate() {
                        mb.teacher[k * ad..(k + 1) * ad]
                            .copy_from_slice(&self.buf.teacher[i * ad..(i + 1) * ad]);
                        mb.teacher_w[k] = self.buf.teacher_w[i];
                    }
                }
                let pd = self.extra.dim;
                if pd > 0 {
                    mb.critic_obs.clear();
                    for &i in &self.indices[chunk_start..end] {
                        mb.critic_obs.extend_from_slice(&self.buf.obs[i * od..(i + 1) * od]);
                        mb.critic_obs.extend_from_slice(&self.buf.critic_extra[i * pd..(i + 1) * pd]);
                    }
                }
                if self.cfg.normalize_advantage {
                    normalize_advantages(&mut mb.advantages);
                }
                let s = minibatch_gradient(
                    &self.model,
                    &self.params,
                    mb,
                    coefs,
                    &mut self.grad_ws,
                    &mut self.grads,
                );
                if !s.loss.is_finite() {
                    return Err(PpoError::Diverged(format!("non-finite loss at update {}", self.iteration)));
                }
                sums.pg_loss += s.pg_loss;
                sums.value_loss += s.value_loss;
                sums.entropy_loss += s.entropy_loss;
                sums.clip_fraction += s.clip_fraction;
                sums.approx_kl += s.approx_kl;
                sums.bc_loss += s.bc_loss;
                count += 1;
                if let Some(tk) = self.cfg.target_kl {
                    if s.approx_kl > 1.5 * tk {
                        continue_training = false;
                        break;
                    }
                }
                last_loss = s.loss;
                clip_grad_norm(&mut self.grads, self.cfg.max_grad_norm as f32);
                self.adam.step(&mut self.params, &self.grads, lr as f32);
            }
            self.n_updates += 1;
            if !continue_training {
                break;
            }
        }
        let c = count.max(1) as f64;
        log.policy_gradient_loss = sums.pg_loss / c;
        log.value_loss = sums.value_loss / c;
        log.entropy_loss = sums.entropy_loss / c;
        log.clip_fraction = sums.clip_fraction / c;
        log.approx_kl = sums.approx_kl / c;
        log.loss = last_loss;
        log.bc_loss = (coefs.bc > 0.0).then(|| sums.bc_loss / c);
        log.learning_rate = lr;
        log.n_updates = self.n_updates;
        log.explained_variance = explained_variance(&self.buf.values, &self.buf.returns);
        let ls = self.model.split(&self.params).1;
        log.std = ls.iter().map(|v| (*v as f64).exp()).sum::<f64>() / ls.len() as f64;
        Ok(())
    }

    /// One iteration: rollout of `n_envs * n_steps` steps, then the update, with the
    /// learning-rate schedule over `total_timesteps`. No files are written.
    pub fn update(&mut self, total_timesteps: u64) -> Result<UpdateLog, PpoError> {
        self.total_timesteps = total_timesteps;
        self.collect_rollout();
        self.iteration += 1;
        let mut log = UpdateLog {
            iteration: self.iteration,
            total_timesteps: self.num_timesteps,
            ..Default::default()
        };
        if !self.ep_info.is_empty() {
            let k = self.ep_info.len() as f64;
            log.ep_rew_mean = Some(self.ep_info.iter().map(|e| e.0).sum::<f64>() / k);
            log.ep_len_mean = Some(self.ep_info.iter().map(|e| e.1 as f64).sum::<f64>() / k);
        }
        self.train_epochs(&mut log)?;
        Ok(log)
    }

    /// Deterministic evaluation on the eval env: `n_episodes` episodes with fixed seeds
    /// (derived from the trainer seed, the same at every evaluation), mean action,
    /// observations normalised with the current statistics (not updated). Returns
    /// (mean raw return, success rate when the env reports success).
    pub fn evaluate(&mut self, n_episodes: usize) -> Result<(f64, Option<f64>), PpoError> {
        let mut env = self.eval_env.take().ok_or_else(|| PpoError::Env("no eval env was given".into()))?;
        let (od, ad) = (env.obs_dim(), env.act_dim());
        let (low, high) = (env.action_low(), env.action_high());
        let (mut raw, mut norm, mut act) = (vec![0.0f32; od], vec![0.0f32; od], vec![0.0f32; ad]);
        let (mut total, mut succ, mut with_info) = (0.0f64, 0usize, 0usize);
        for k in 0..n_episodes {
            let seed = self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(0xE7A1_0000 + k as u64);
            env.reset(seed, &mut raw);
            let mut steps = 0u64;
            loop {
                self.normalize_one(&raw, &mut norm);
                self.model.actor.forward(self.model.split(&self.params).0, &norm, 1, &mut self.one_actor);
                for j in 0..ad {
                    act[j] = self.one_actor.output()[j].clamp(low[j], high[j]);
                }
                let s = env.step(&act, &mut raw);
                total += s.reward as f64;
                steps += 1;
                if s.done() || steps > 10_000_000 {
                    if let Some(ok) = s.success {
                        with_info += 1;
                        succ += ok as usize;
                    }
                    break;
                }
            }
        }
        self.eval_env = Some(env);
        let mean = total / n_episodes.max(1) as f64;
        Ok((mean, (with_info > 0).then(|| succ as f64 / with_info as f64)))
    }

    /// Writes a checkpoint directory (`model.safetensors` + `model.json`) atomically,
    /// with the full training state for exact resume.
    pub fn save_checkpoint(&self, dir: &Path, env_meta: &serde_json::Value) -> Result<(), PpoError> {
        let st = TrainingState {
            seed: self.seed,
            total_timesteps: self.total_timesteps,
            num_timesteps: self.num_timesteps,
            n_updates: self.n_updates,
            iteration: self.iteration,
            adam_t: self.adam.t,
            rng: RngState::capture(&self.rng),
            reward_norm: self.rew_norm.clone(),
            envs: self.venv.save_state(),
            last_obs: self.last_obs.clone(),
            last_episode_starts: self.last_episode_starts.clone(),
            ep_info: self.ep_info.iter().copied().collect(),
            next_eval: self.next_eval,
            next_checkpoint: self.next_checkpoint,
            best_eval: self.best_eval,
            last_critic_extra: self.extra.last.clone(),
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

    /// Trains until `opts.total_timesteps` env steps: updates, CSV log
    /// (`out_dir/progress.csv`), evaluation every `eval_freq` steps, checkpoints
    /// (`out_dir/checkpoints/{last,best,step-N}`), progress bar.
    pub fn learn(&mut self, opts: &TrainOptions) -> Result<TrainSummary, PpoError> {
        self.learn_with(opts, &mut |_| true)
    }

    /// [`Trainer::learn`], calling `on_update` with every update's statistics once its
    /// CSV row and checkpoints are written (so a caller that stops here can resume from
    /// `last`). Training stops early when `on_update` returns false.
    pub fn learn_with(
        &mut self,
        opts: &TrainOptions,
        on_update: &mut dyn FnMut(&UpdateLog) -> bool,
    ) -> Result<TrainSummary, PpoError> {
        use std::io::IsTerminal;
        let start = Instant::now();
        let start_steps = self.num_timesteps;
        if self.iteration == 0 {
            self.next_eval = opts.eval_freq;
            self.next_checkpoint = opts.checkpoint_freq;
        }
        let mut csv = match &opts.out_dir {
            Some(d) => {
                std::fs::create_dir_all(d.join("checkpoints"))
                    .map_err(|source| PpoError::Io { path: d.clone(), source })?;
                Some(CsvLog::open(&d.join("progress.csv"))?)
            }
            None => None,
        };
        let bar = if opts.progress && std::io::stderr().is_terminal() {
            indicatif::ProgressBar::new(opts.total_timesteps)
        } else {
            indicatif::ProgressBar::hidden()
        };
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps {per_sec} eta {eta} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_position(self.num_timesteps);
        let mut summary = TrainSummary::default();
        while self.num_timesteps < opts.total_timesteps {
            let mut log = self.update(opts.total_timesteps)?;
            let el = start.elapsed().as_secs_f64();
            log.time_elapsed = el;
            log.fps = (self.num_timesteps - start_steps) as f64 / el.max(1e-9);
            let mut new_best = false;
            if opts.eval_freq > 0 && self.eval_env.is_some() && self.num_timesteps >= self.next_eval {
                while self.next_eval <= self.num_timesteps {
                    self.next_eval += opts.eval_freq;
                }
                let (m, s) = self.evaluate(opts.n_eval_episodes)?;
                log.eval_mean_reward = Some(m);
                log.eval_success_rate = s;
                if self.best_eval.is_none_or(|b| m > b) {
                    self.best_eval = Some(m);
                    new_best = true;
                }
            }
            let mut periodic = false;
            if opts.checkpoint_freq > 0 && self.num_timesteps >= self.next_checkpoint {
                while self.next_checkpoint <= self.num_timesteps {
                    self.next_checkpoint += opts.checkpoint_freq;
                }
                periodic = true;
            }
            if let Some(d) = &opts.out_dir {
                let ck = d.join("checkpoints");
                if new_best {
                    self.save_checkpoint(&ck.join("best"), &opts.env_meta)?;
                }
                if periodic {
                    self.save_checkpoint(&ck.join(format!("step-{}", self.num_timesteps)), &opts.env_meta)?;
                }
                self.save_checkpoint(&ck.join("last"), &opts.env_meta)?;
            }
            if let Some(c) = csv.as_mut() {
                c.write_row(&log.row())?;
            }
            bar.set_position(self.num_timesteps);
            bar.set_message(format!(
                "ep_rew {:.1}{}",
                log.ep_rew_mean.unwrap_or(f64::NAN),
                log.eval_mean_reward.map(|m| format!(" eval {m:.1}")).unwrap_or_default()
            ));
            let go_on = on_update(&log);
            summary.updates.push(log);
            if !go_on {
                break;
            }
        }
        bar.finish_and_clear();
        summary.best_eval = self.best_eval;
        summary.total_timesteps = self.num_timesteps;
        Ok(summary)
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
mod tests {
    use super::*;
    use rand::Rng;

    /// The full PPO loss gradient (surrogate incl. clipped samples, entropy, clipped value
    /// loss) against central finite differences of the reported loss, for every
    /// parameter of a small actor-critic.
    #[test]
    fn minibatch_gradient_matches_finite_differences() {
        let cfg = PpoConfig {
            net_arch: crate::config::NetArch { pi: vec![6, 5], vf: vec![4] },
            log_std_init: -0.3,
            ..PpoConfig::paper()
        };
        // An asymmetric critic (two privileged features after the three observations),
        // so its input rows are checked too.
        let model = ActorCritic::asymmetric(3, 2, 2, &cfg);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut params = model.init_params(&cfg, &mut rng);
        for p in params.iter_mut() {
            *p += rng.random_range(-0.3..0.3);
        }
        let b = 8;
        let obs: Vec<f32> = (0..b * 3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let extra: Vec<f32> = (0..b * 2).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut critic_obs = Vec::new();
        critic_rows(&obs, &extra, 3, 2, &mut critic_obs);
        let mut mb = Minibatch {
            critic_obs,
            obs,
            actions: (0..b * 2).map(|_| rng.random_range(-1.0..1.0)).collect(),
            old_log_prob: vec![0.0; b],
            old_values: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
            advantages: (0..b).map(|_| rng.random_range(-2.0..2.0)).collect(),
            returns: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
            teacher: (0..b * 2).map(|_| rng.random_range(-1.0..1.0)).collect(),
            teacher_w: (0..b).map(|i| if i % 3 == 1 { 0.0 } else { 1.0 }).collect(),
        };
        // Old log-probs: current ones shifted so ratios fall well inside and well outside
        // the clip range (away from the kinks at 1 +- clip).
        let mut ws = model.actor.workspace(b);
        model.actor.forward(model.split(&params).0, &mb.obs, b, &mut ws);
        for i in 0..b {
            let lp = crate::loss::gaussian_log_prob(
                &mb.actions[i * 2..i * 2 + 2],
                &ws.output()[i * 2..i * 2 + 2],
                model.split(&params).1,
            );
            mb.old_log_prob[i] = lp - [0.0, 0.5, -0.5, 0.05, -0.6, 0.7, 0.02, -0.04][i];
        }
        // The imitation term (bc > 0, some samples unlabelled) is part of the checked loss.
        let cases = [
            (None, 0.0, false, 1.0),
            (Some(0.3f32), 0.0, false, 1.0),
            (None, 0.7f32, false, 1.0),
            (None, 0.7, true, 0.4),
        ];
        for (clip_vf, bc, bc_nll, ppo_w) in cases {
            let c = LossCoefs { clip: 0.2, clip_vf, ent_coef: 0.05, vf_coef: 0.5, bc, bc_nll, ppo_w };
            let mut gws = GradWorkspace::new(&model, b);
            let mut grads = vec![0.0; params.len()];
            minibatch_gradient(&model, &params, &mb, c, &mut gws, &mut grads);
            let loss = |p: &[f32]| {
                let mut g = vec![0.0; p.len()];
                let mut w = GradWorkspace::new(&model, b);
                minibatch_gradient(&model, p, &mb, c, &mut w, &mut g).loss
            };
            let eps = 1e-3f32;
            for i in 0..params.len() {
                let mut p = params.clone();
                p[i] += eps;
                let lp = loss(&p);
                p[i] -= 2.0 * eps;
                let lm = loss(&p);
                let fd = (lp - lm) / (2.0 * eps as f64);
                let g = grads[i] as f64;
                assert!(
                    (fd - g).abs() <= 2e-3 + 2e-2 * g.abs(),
                    "param {i} ({clip_vf:?}, bc {bc}): {g} vs fd {fd}"
                );
            }
        }
    }
}
