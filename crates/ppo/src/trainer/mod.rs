//! The PPO trainer (SB3 `PPO.learn`: `collect_rollouts` then `train`, repeated).
//!
//! One module per stage: `rollout` (the rollout storage, the per-step scratch and
//! `collect_rollouts`), `minibatch` (one minibatch's loss and gradient), `update` (SB3
//! `train`: the epochs and their statistics), `learn` (the loop with its log,
//! evaluations and checkpoints), `resume` (training checkpoints), `progress` (the
//! counters a checkpoint carries over) and `critic_extra` (the asymmetric critic's
//! privileged features).

mod critic_extra;
mod learn;
mod minibatch;
mod progress;
mod resume;
mod rollout;
#[cfg(test)]
mod tests;
mod update;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::config::PpoConfig;
use crate::env::{Env, EnvFactory};
use crate::error::PpoError;
use crate::model::{ActorCritic, ActorWorkspace};
use crate::normalize::{normalize_obs, observe_batch, RewardNormalizer, RunningMeanStd};
use crate::optim::Adam;
use crate::vec_env::{EnvParallelism, VecEnv};

use critic_extra::CriticExtra;
use rollout::{RolloutBuffer, RolloutScratch};
use update::UpdateScratch;

pub use learn::{TrainOptions, TrainSummary};
pub(crate) use minibatch::{minibatch_gradient, GradWorkspace, LossCoefs, Minibatch};
pub use progress::{Bookkeeping, Progress, EPISODE_WINDOW};
pub use update::UpdateLog;

/// PPO trainer over `cfg.n_envs` parallel environments.
pub struct Trainer {
    cfg: PpoConfig,
    model: ActorCritic,
    /// Flat parameters `[actor | log_std | critic]` and their gradient.
    params: Vec<f32>,
    grads: Vec<f32>,
    adam: Adam,
    venv: VecEnv,
    eval_env: Option<Box<dyn Env>>,
    obs_rms: RunningMeanStd,
    rew_norm: RewardNormalizer,
    /// Initialisation and minibatch shuffling stream (the envs own theirs).
    rng: ChaCha8Rng,
    seed: u64,
    progress: Progress,
    bookkeeping: Bookkeeping,
    /// Normalised observation of every env's current state, and whether it is the first
    /// of an episode: where the next rollout step starts.
    last_obs: Vec<f32>,
    last_episode_starts: Vec<bool>,
    /// The recurrent actor's state in every env (`n_envs x hidden`; empty without one),
    /// after the last step: where the next rollout step's state starts.
    hidden: Vec<f32>,
    extra: CriticExtra,
    buf: RolloutBuffer,
    scratch: RolloutScratch,
    batch: UpdateScratch,
    /// The actor over one observation, for evaluation.
    eval_actor: ActorWorkspace,
    /// The environment's anchors, when the anchor term is on (else empty).
    anchors: Anchors,
}

/// The anchors ([`Env::anchors`]) as rows: raw observations and their actions.
#[derive(Debug, Clone, Default)]
struct Anchors {
    obs: Vec<f32>,
    actions: Vec<f32>,
}

impl Anchors {
    /// The envs' anchors (env 0's), checked against their sizes; an error names
    /// `anchor_coef` when there are none.
    fn of(venv: &VecEnv, coef: f64) -> Result<Anchors, PpoError> {
        let list = venv.anchors();
        if list.is_empty() {
            return Err(PpoError::Config(crate::error::ConfigError::new(
                "anchor_coef",
                format!("is {coef} but the environment has no anchors (Env::anchors); set it to 0"),
            )));
        }
        let (od, ad) = (venv.obs_dim(), venv.act_dim());
        let mut a = Anchors::default();
        for (k, x) in list.iter().enumerate() {
            if x.obs.len() != od || x.action.len() != ad {
                return Err(PpoError::Env(format!(
                    "anchor {k}: {} observations and {} actions for an env of {od} and {ad}",
                    x.obs.len(),
                    x.action.len()
                )));
            }
            if x.obs.iter().chain(&x.action).any(|v| !v.is_finite()) {
                return Err(PpoError::Env(format!("anchor {k} is not finite")));
            }
            a.obs.extend_from_slice(&x.obs);
            a.actions.extend_from_slice(&x.action);
        }
        Ok(a)
    }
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
        let (od, ad, pd) = (venv.obs_dim(), venv.act_dim(), venv.extra_dim());
        if cfg.mirror_coef > 0.0 && venv.mirror().is_none() {
            return Err(PpoError::Config(crate::error::ConfigError::new(
                "mirror_coef",
                format!(
                    "is {} but the environment has no mirror symmetry (Env::mirror); set it to 0",
                    cfg.mirror_coef
                ),
            )));
        }
        let anchors =
            if cfg.anchor_coef > 0.0 { Anchors::of(&venv, cfg.anchor_coef)? } else { Anchors::default() };
        let eval_env = make_eval_env.map(|f| f(0));
        if let Some(e) = &eval_env {
            if e.obs_dim() != od || e.act_dim() != ad {
                return Err(PpoError::Env("eval env sizes differ from the training env".into()));
            }
        }
        let model = ActorCritic::asymmetric(od, ad, pd, &cfg);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let params = model.init_params(&cfg, &mut rng);
        let (n, np) = (cfg.n_envs, model.param_count());
        let mut t = Trainer {
            grads: vec![0.0; np],
            adam: Adam::new(np, cfg.adam_beta1 as f32, cfg.adam_beta2 as f32, cfg.adam_eps as f32),
            obs_rms: RunningMeanStd::new(od),
            rew_norm: RewardNormalizer::new(n),
            progress: Progress::default(),
            bookkeeping: Bookkeeping::default(),
            last_obs: vec![0.0; n * od],
            last_episode_starts: vec![true; n],
            hidden: vec![0.0; n * model.hidden_dim()],
            extra: CriticExtra::new(pd, n),
            buf: RolloutBuffer::new(&cfg, od, ad, pd, model.hidden_dim()),
            scratch: RolloutScratch::new(&model, n),
            batch: UpdateScratch::new(&model, &cfg),
            eval_actor: model.actor_workspace(1),
            anchors,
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
        t.venv.reset_all(&mut t.scratch.raw_obs);
        t.observe();
        t.last_obs.copy_from_slice(&t.scratch.norm_obs);
        t.extra.observe(&t.venv, &t.cfg);
        Ok(t)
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
        self.progress.num_timesteps
    }
    /// `total_timesteps` of the run this trainer belongs to (0 before `learn`).
    pub fn total_timesteps(&self) -> u64 {
        self.progress.total_timesteps
    }
    /// The counters a checkpoint carries over (steps, epochs, updates, run length).
    pub fn progress(&self) -> &Progress {
        &self.progress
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

    /// Takes in the envs' new raw observations (`scratch.raw_obs`): updates the
    /// observation statistics with them (when `normalize_obs`) and normalises them into
    /// `scratch.norm_obs`.
    fn observe(&mut self) {
        let s = &mut self.scratch;
        if self.cfg.normalize_obs {
            let (clip, eps) = (self.cfg.clip_obs, self.cfg.norm_epsilon);
            observe_batch(&mut self.obs_rms, &s.raw_obs, clip, eps, &mut s.f64_tmp, &mut s.norm_obs);
        } else {
            s.norm_obs.copy_from_slice(&s.raw_obs);
        }
    }
}

/// `raw` normalised with `rms` (not updated) into `out`, or copied when `cfg` does not
/// normalise observations.
fn normalize_row(cfg: &PpoConfig, rms: &RunningMeanStd, raw: &[f32], out: &mut [f32]) {
    if cfg.normalize_obs {
        normalize_obs(rms, raw, cfg.clip_obs, cfg.norm_epsilon, out);
    } else {
        out.copy_from_slice(raw);
    }
}
