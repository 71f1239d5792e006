//! PPO hyperparameters with Stable-Baselines3 names and semantics.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// Hidden-layer activation of both MLPs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// Hyperbolic tangent (SB3's default for PPO). Evaluated with a rational
    /// approximation accurate to a few 1e-7 (see `docs/nn-layer.md`).
    Tanh,
    /// Rectified linear unit.
    Relu,
}

/// Learning-rate schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LrSchedule {
    /// `learning_rate` throughout.
    Constant,
    /// SB3 `linear_schedule`: `learning_rate * (1 - num_timesteps / total_timesteps)`,
    /// evaluated at the start of each update (after its rollout), reaching 0 at the end.
    Linear,
}

/// Hidden-layer sizes of the separate actor (`pi`) and critic (`vf`) MLPs (SB3
/// `net_arch = dict(pi=[..], vf=[..])`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetArch {
    /// Actor hidden sizes (default `[64, 64]`).
    pub pi: Vec<usize>,
    /// Critic hidden sizes (default `[64, 64]`).
    pub vf: Vec<usize>,
}

impl Default for NetArch {
    fn default() -> Self {
        NetArch { pi: vec![64, 64], vf: vec![64, 64] }
    }
}

/// All PPO hyperparameters. Names follow Stable-Baselines3 (`PPO(...)` arguments plus the
/// `VecNormalize` wrapper and policy kwargs); `Default` is [`PpoConfig::paper`].
///
/// In TOML every field is optional (missing fields keep the paper's value); unknown
/// fields are refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Number of parallel environments (default 4).
    pub n_envs: usize,
    /// Steps collected per environment per update, SB3 `n_steps` (default 512, so
    /// `n_envs * n_steps` = 2,048 samples per update as in the paper).
    pub n_steps: usize,
    /// Minibatch size in samples (default 64). A last partial minibatch is used as in SB3.
    pub batch_size: usize,
    /// Passes over the rollout per update (default 10).
    pub n_epochs: usize,
    /// Initial Adam learning rate (default 3e-4).
    pub learning_rate: f64,
    /// Learning-rate schedule (default `linear`, decaying to 0).
    pub lr_schedule: LrSchedule,
    /// Discount factor, in [0, 1] (default 0.99).
    pub gamma: f64,
    /// GAE lambda, in [0, 1] (default 0.95).
    pub gae_lambda: f64,
    /// PPO surrogate clip range epsilon, > 0 (default 0.2).
    pub clip_range: f64,
    /// Optional value-function clip range (SB3 `clip_range_vf`; default none = no clipping).
    pub clip_range_vf: Option<f64>,
    /// Normalise advantages per minibatch (mean 0, std 1; default true).
    pub normalize_advantage: bool,
    /// Entropy coefficient (default 0.01).
    pub ent_coef: f64,
    /// Value-loss coefficient (default 0.5).
    pub vf_coef: f64,
    /// Global gradient-norm clip, > 0 (default 0.5).
    pub max_grad_norm: f64,
    /// Optional target KL: stop the update's epochs once a minibatch's approximate KL
    /// exceeds `1.5 * target_kl` (SB3 semantics; default none).
    pub target_kl: Option<f64>,
    /// Adam epsilon (default 1e-5, SB3's PPO value).
    pub adam_eps: f64,
    /// Adam beta1 (default 0.9).
    pub adam_beta1: f64,
    /// Adam beta2 (default 0.999).
    pub adam_beta2: f64,
    /// Initial value of the state-independent log standard deviation (default 0.0).
    pub log_std_init: f64,
    /// Orthogonal initialisation (gains sqrt 2 hidden, 0.01 policy head, 1 value head;
    /// biases 0). When false, PyTorch's default uniform init is used (default true).
    pub ortho_init: bool,
    /// Hidden layers of actor and critic (default `[64, 64]` each).
    pub net_arch: NetArch,
    /// Hidden activation (default `tanh`).
    pub activation: Activation,
    /// Running observation normalisation (SB3 `VecNormalize(norm_obs=True)`, default true).
    pub normalize_obs: bool,
    /// Reward normalisation by the running std of the discounted return
    /// (`VecNormalize(norm_reward=True)`, default true).
    pub normalize_reward: bool,
    /// Clip of normalised observations, > 0 (default 10).
    pub clip_obs: f64,
    /// Clip of normalised rewards, > 0 (default 10).
    pub clip_reward: f64,
    /// Epsilon added to variances before the square root in the normalisers (default 1e-8).
    pub norm_epsilon: f64,
    /// Weight of the imitation term `bc_coef * mean (mu(s) - a_teacher(s))^2` in the actor
    /// loss, on the states the policy itself visits (DAgger labels, asked of the
    /// environment's teacher through [`crate::Env::teacher_action`]). 0 (the default) is
    /// plain PPO; range [0, 1000].
    #[serde(skip_serializing_if = "is_zero")]
    pub bc_coef: f64,
    /// Fraction of `total_timesteps` over which the imitation weight falls linearly from
    /// `bc_coef` to 0; the rest of the run is plain PPO fine-tuning. Range (0, 1]
    /// (default 1).
    #[serde(skip_serializing_if = "is_one")]
    pub bc_anneal_frac: f64,
    /// The imitation term's form: `mse`, the squared gap of the mean (default), or `nll`,
    /// the negative log-likelihood of the teacher's action under the policy's Gaussian,
    /// which also fits its standard deviation to the gap.
    #[serde(skip_serializing_if = "BcObjective::is_default")]
    pub bc_objective: BcObjective,
    /// Hand over from imitation to PPO: the surrogate and entropy terms are weighted by
    /// `1 - w / bc_coef` (w the imitation weight now), so the actor starts as pure
    /// imitation (DAgger) and ends as pure PPO; the critic learns throughout. Default
    /// false (both terms at full weight from the start).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub bc_handover: bool,
    /// Weight of the mirror term `mirror_coef * mean (mu(s) - m_a(mu(m(s))))^2` in the
    /// actor loss, over every state of the rollout: the policy is pulled towards
    /// commuting with the environment's reflection `m` ([`crate::Env::mirror`]; for a
    /// navigation task, a left-right mirror image of the state asks for the opposite
    /// turn), so a state that is its own mirror image gets no turn. The gradient flows
    /// through both means. 0 (the default) is none; range [0, 1000].
    #[serde(skip_serializing_if = "is_zero")]
    pub mirror_coef: f64,
    /// Weight of the anchor term `anchor_coef * mean_k |mu(s_k) - a_k|^2` in the actor
    /// loss, over the environment's anchors ([`crate::Env::anchors`]: states whose best
    /// action is known, such as nothing in range and the target dead ahead), up to 32 of
    /// them added to every minibatch (taken in turn when there are more), so the policy
    /// keeps that action there however rarely its rollouts visit them. Not annealed. 0
    /// (the default) is none; range [0, 1000].
    #[serde(skip_serializing_if = "is_zero")]
    pub anchor_coef: f64,
    /// A recurrent actor: a GRU over the normalised observation whose state, with the
    /// observation, feeds the actor's MLP (`net_arch.pi`), trained by backpropagation
    /// through time over sequences of the rollout. Absent (the default): a feedforward
    /// actor. The critic stays feedforward.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recurrent: Option<Recurrent>,
}

/// The recurrent actor's shape and training ([`PpoConfig::recurrent`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recurrent {
    /// Size of the GRU's state (range [1, 256]).
    pub hidden: usize,
    /// Steps per training sequence (range [1, n_steps]; must divide `n_steps` and
    /// `batch_size`). Each sequence starts from the state the rollout had there and
    /// restarts from zeros at an episode's start; gradients flow back at most this far.
    pub seq_len: usize,
}

/// Form of the imitation term ([`PpoConfig::bc_objective`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BcObjective {
    /// `mean w (mu - a*)^2`.
    #[default]
    Mse,
    /// `mean w (-log pi(a* | s))`.
    Nll,
}

impl BcObjective {
    fn is_default(&self) -> bool {
        *self == BcObjective::Mse
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig::paper()
    }
}

impl PpoConfig {
    /// The paper's settings (SPEC section 9): 2,048 samples per update (4 envs x 512),
    /// minibatch 64, 10 epochs, Adam lr 3e-4 (eps 1e-5) decaying linearly to 0, gamma 0.99,
    /// lambda 0.95, clip 0.2, ent 0.01, vf 0.5, grad-norm 0.5, [64, 64] tanh actor and
    /// critic, obs and reward normalisation (clip 10).
    pub fn paper() -> Self {
        PpoConfig {
            n_envs: 4,
            n_steps: 512,
            batch_size: 64,
            n_epochs: 10,
            learning_rate: 3e-4,
            lr_schedule: LrSchedule::Linear,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: 0.2,
            clip_range_vf: None,
            normalize_advantage: true,
            ent_coef: 0.01,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            target_kl: None,
            adam_eps: 1e-5,
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            log_std_init: 0.0,
            ortho_init: true,
            net_arch: NetArch::default(),
            activation: Activation::Tanh,
            normalize_obs: true,
            normalize_reward: true,
            clip_obs: 10.0,
            clip_reward: 10.0,
            norm_epsilon: 1e-8,
            bc_coef: 0.0,
            bc_anneal_frac: 1.0,
            bc_objective: BcObjective::Mse,
            bc_handover: false,
            mirror_coef: 0.0,
            anchor_coef: 0.0,
            recurrent: None,
        }
    }

    /// Settings that solve Pendulum-v1 (rl-baselines3-zoo's without gSDE, but 256 steps
    /// per env instead of 1024: more updates per sample, measured in `docs/ppo.md`): 4 envs
    /// x 256 steps, gamma 0.9, lambda 0.95, 10 epochs, minibatch 64, ent 0, constant lr 1e-3,
    /// clip 0.2, obs and reward normalisation.
    pub fn pendulum() -> Self {
        PpoConfig {
            n_envs: 4,
            n_steps: 256,
            gamma: 0.9,
            gae_lambda: 0.95,
            ent_coef: 0.0,
            learning_rate: 1e-3,
            lr_schedule: LrSchedule::Constant,
            ..PpoConfig::paper()
        }
    }

    /// Samples per update: `n_envs * n_steps`.
    pub fn rollout_size(&self) -> usize {
        self.n_envs * self.n_steps
    }

    /// Minibatches per epoch (the last one may be partial).
    pub fn minibatches_per_epoch(&self) -> usize {
        self.rollout_size().div_ceil(self.batch_size.max(1))
    }

    /// Parses TOML (missing fields keep the paper's values) and validates.
    pub fn from_toml_str(s: &str) -> Result<PpoConfig, ConfigError> {
        let cfg: PpoConfig =
            toml::from_str(s).map_err(|e| ConfigError::new("ppo", format!("TOML error: {}", e.message())))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Parses TOML on top of `self` (fields missing from `s` keep `self`'s values, e.g. a
    /// preset's) and validates.
    pub fn merge_toml_str(&self, s: &str) -> Result<PpoConfig, ConfigError> {
        let err = |e: String| ConfigError::new("ppo", format!("TOML error: {e}"));
        let mut base: toml::Table = toml::from_str(&self.to_toml_string()).map_err(|e| err(e.to_string()))?;
        let over: toml::Table = toml::from_str(s).map_err(|e| err(e.message().to_string()))?;
        for (k, v) in over {
            base.insert(k, v);
        }
        let merged = toml::to_string(&base).map_err(|e| err(e.to_string()))?;
        PpoConfig::from_toml_str(&merged)
    }

    /// Serialises to TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every field; the error names the first offending field and its range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_rollout()?;
        self.validate_update()?;
        self.validate_optimizer()?;
        self.validate_network()?;
        self.validate_normalization()?;
        self.validate_imitation()?;
        self.validate_recurrent()
    }

    fn validate_recurrent(&self) -> Result<(), ConfigError> {
        let Some(r) = self.recurrent else { return Ok(()) };
        if !(1..=crate::gru::MAX_HIDDEN).contains(&r.hidden) {
            return Err(ConfigError::new(
                "recurrent.hidden",
                format!("must be in [1, {}], got {}", crate::gru::MAX_HIDDEN, r.hidden),
            ));
        }
        if r.seq_len == 0
            || !self.n_steps.is_multiple_of(r.seq_len)
            || !self.batch_size.is_multiple_of(r.seq_len)
        {
            return Err(ConfigError::new(
                "recurrent.seq_len",
                format!(
                    "must be >= 1 and divide n_steps ({}) and batch_size ({}), got {}",
                    self.n_steps, self.batch_size, r.seq_len
                ),
            ));
        }
        if self.mirror_coef > 0.0 {
            return Err(ConfigError::new(
                "mirror_coef",
                format!("is {} but a recurrent actor has no mirror term; set it to 0", self.mirror_coef),
            ));
        }
        Ok(())
    }

    fn validate_rollout(&self) -> Result<(), ConfigError> {
        pos_int("n_envs", self.n_envs)?;
        pos_int("n_steps", self.n_steps)?;
        pos_int("batch_size", self.batch_size)?;
        if self.n_envs * self.n_steps < 2 {
            return Err(ConfigError::new("n_steps", "n_envs * n_steps must be >= 2"));
        }
        if self.batch_size > self.rollout_size() {
            return Err(ConfigError::new(
                "batch_size",
                format!(
                    "must be in [1, n_envs * n_steps = {}], got {}",
                    self.rollout_size(),
                    self.batch_size
                ),
            ));
        }
        Ok(())
    }

    fn validate_update(&self) -> Result<(), ConfigError> {
        pos_int("n_epochs", self.n_epochs)?;
        positive("learning_rate", self.learning_rate)?;
        range("gamma", self.gamma, 0.0, 1.0)?;
        range("gae_lambda", self.gae_lambda, 0.0, 1.0)?;
        positive("clip_range", self.clip_range)?;
        if let Some(v) = self.clip_range_vf {
            positive("clip_range_vf", v)?;
        }
        finite("ent_coef", self.ent_coef)?;
        range("vf_coef", self.vf_coef, 0.0, f64::MAX)?;
        positive("max_grad_norm", self.max_grad_norm)?;
        if let Some(v) = self.target_kl {
            positive("target_kl", v)?;
        }
        Ok(())
    }

    fn validate_optimizer(&self) -> Result<(), ConfigError> {
        positive("adam_eps", self.adam_eps)?;
        for (field, beta) in [("adam_beta1", self.adam_beta1), ("adam_beta2", self.adam_beta2)] {
            if !(0.0..1.0).contains(&beta) {
                return Err(ConfigError::new(field, format!("must be in [0, 1), got {beta}")));
            }
        }
        Ok(())
    }

    fn validate_network(&self) -> Result<(), ConfigError> {
        range("log_std_init", self.log_std_init, -20.0, 5.0)?;
        for (name, layers) in [("net_arch.pi", &self.net_arch.pi), ("net_arch.vf", &self.net_arch.vf)] {
            if layers.iter().any(|&h| h == 0 || h > 4096) {
                return Err(ConfigError::new(
                    name,
                    format!("layer sizes must be in [1, 4096], got {layers:?}"),
                ));
            }
        }
        Ok(())
    }

    fn validate_normalization(&self) -> Result<(), ConfigError> {
        positive("clip_obs", self.clip_obs)?;
        positive("clip_reward", self.clip_reward)?;
        positive("norm_epsilon", self.norm_epsilon)
    }

    fn validate_imitation(&self) -> Result<(), ConfigError> {
        range("bc_coef", self.bc_coef, 0.0, 1000.0)?;
        range("mirror_coef", self.mirror_coef, 0.0, 1000.0)?;
        range("anchor_coef", self.anchor_coef, 0.0, 1000.0)?;
        if !(self.bc_anneal_frac > 0.0 && self.bc_anneal_frac <= 1.0) {
            return Err(ConfigError::new(
                "bc_anneal_frac",
                format!("must be in (0, 1], got {}", self.bc_anneal_frac),
            ));
        }
        Ok(())
    }
}

fn pos_int(field: &str, v: usize) -> Result<(), ConfigError> {
    if v == 0 {
        return Err(ConfigError::new(field, "must be >= 1"));
    }
    Ok(())
}

fn range(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if !v.is_finite() || v < lo || v > hi {
        return Err(ConfigError::new(field, format!("must be in [{lo}, {hi}], got {v}")));
    }
    Ok(())
}

fn positive(field: &str, v: f64) -> Result<(), ConfigError> {
    if !v.is_finite() || v <= 0.0 {
        return Err(ConfigError::new(field, format!("must be finite and > 0, got {v}")));
    }
    Ok(())
}

fn finite(field: &str, v: f64) -> Result<(), ConfigError> {
    if !v.is_finite() {
        return Err(ConfigError::new(field, format!("must be finite, got {v}")));
    }
    Ok(())
}
