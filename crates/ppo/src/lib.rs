//! trinav-ppo: Proximal Policy Optimisation for continuous actions with
//! Stable-Baselines3 semantics.
//!
//! * [`Env`] / [`Step`]: the Gymnasium-like environment seam.
//! * [`PpoConfig`]: every hyperparameter, SB3 names, [`PpoConfig::paper`] preset.
//! * [`Trainer`]: rollouts over parallel envs, GAE, clipped-surrogate updates, CSV log,
//!   evaluation, checkpoints and exact resume.
//! * [`Policy`]: inference-only deterministic policy loaded from a checkpoint.
//! * [`Mlp`]: the hand-written MLP (forward + manual backward over `matrixmultiply`).
//! * [`gru::Gru`]: the recurrent actor's GRU cell, with backpropagation through time.
//! * [`envs::Pendulum`]: Gymnasium's Pendulum-v1, the learning check.
#![warn(missing_docs)]

pub mod bench;
pub mod checkpoint;
pub mod config;
pub mod env;
pub mod envs;
pub mod error;
pub mod gae;
pub mod gru;
pub mod log;
pub mod loss;
pub mod mlp;
pub mod model;
pub mod normalize;
pub mod optim;
pub mod policy;
pub mod trainer;
pub mod vec_env;

pub use checkpoint::CheckpointMeta;
pub use config::{Activation, BcObjective, LrSchedule, NetArch, PpoConfig, Recurrent};
pub use env::{Anchor, Env, EnvFactory, Mirror, Step};
pub use error::{CheckpointError, ConfigError, PpoError};
pub use mlp::Mlp;
pub use model::ActorCritic;
pub use policy::Policy;
pub use trainer::{TrainOptions, TrainSummary, Trainer, UpdateLog};
