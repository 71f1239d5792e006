//! Training a preset: the NavEnv factory, the checkpoint's environment description, and
//! the one entry point every front end starts or resumes a run through ([`TrainRun`]:
//! `trinav train`, [`train_preset`], Python's `trinav.train`), so a resume is checked the
//! same way wherever it comes from.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::config::NavEnvConfig;
use crate::env::NavEnv;
use crate::meta::EnvMeta;
use crate::presets::Preset;
use trinav_core::io::{DirLock, IoError, LockError};
use trinav_ppo::envs::Pendulum;
use trinav_ppo::{Env, EnvFactory, PpoConfig, PpoError, TrainOptions, TrainSummary, Trainer, UpdateLog};

/// A factory of navigation environments with this (validated) configuration.
pub fn factory(cfg: &NavEnvConfig) -> Box<EnvFactory> {
    let cfg = cfg.clone();
    Box::new(move |_i: usize| -> Box<dyn Env> {
        Box::new(NavEnv::new(cfg.clone()).expect("validated config"))
    })
}

/// The environment description stored in a preset's checkpoints.
pub fn env_meta(cfg: &NavEnvConfig, preset: Option<&str>) -> Result<EnvMeta, trinav_core::ConfigError> {
    let env = NavEnv::new(cfg.clone())?;
    let scenario = crate::env::sample_world(
        &cfg.world,
        &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0),
    )
    .0;
    Ok(EnvMeta::of(cfg, preset, &scenario.sensors.beams, scenario.sensors.max_range, env.obs_dim()))
}

/// Evaluation during training: every this many steps (the paper's 10,000).
pub const EVAL_FREQ: u64 = 10_000;
/// Episodes per evaluation during training (they select the `best` checkpoint).
pub const EVAL_EPISODES: usize = 20;

/// Builds a trainer for an environment configuration (validated) and PPO settings.
pub fn trainer(cfg: &NavEnvConfig, ppo: &PpoConfig, seed: u64) -> Result<Trainer, PpoError> {
    cfg.validate().map_err(|e| PpoError::Env(e.to_string()))?;
    Trainer::new(ppo.clone(), factory(cfg), Some(factory(cfg)), seed)
}

/// Trains `preset` for `steps` environment steps with `seed` into `out_dir`
/// (`progress.csv`, `checkpoints/{best,last,step-N}`, `config.toml`), or resumes from
/// `resume` (a checkpoint directory written by an earlier run of the same preset and
/// seed): a [`TrainRun`] with a periodic checkpoint every 100,000 steps.
pub fn train_preset(
    preset: &Preset,
    steps: u64,
    seed: u64,
    out_dir: &Path,
    resume: Option<&Path>,
    progress: bool,
) -> Result<TrainSummary, TrainError> {
    let run = TrainRun {
        steps: Some(steps),
        seed: Some(seed),
        resume: resume.map(Path::to_path_buf),
        out_dir: Some(out_dir.to_path_buf()),
        checkpoint_freq: 100_000,
        progress,
        ..TrainRun::preset(preset)
    };
    Ok(run.start()?.learn()?.summary)
}

/// What a run trains on.
// One value per run: the size of the navigation variant costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum TrainEnv {
    /// A navigation environment, from the preset `preset` (none: a custom one).
    Nav {
        /// The environment (validated when the run starts).
        env: NavEnvConfig,
        /// The preset's name, recorded in the checkpoints' `env_meta`.
        preset: Option<String>,
    },
    /// Gymnasium's Pendulum-v1, the learner's check (`trinav_ppo::envs::Pendulum`).
    Pendulum,
}

impl TrainEnv {
    fn validate(&self) -> Result<(), TrainError> {
        match self {
            TrainEnv::Nav { env, .. } => Ok(env.validate()?),
            TrainEnv::Pendulum => Ok(()),
        }
    }

    fn factory(&self) -> Box<EnvFactory> {
        match self {
            TrainEnv::Nav { env, .. } => factory(env),
            TrainEnv::Pendulum => Box::new(|_i: usize| Box::new(Pendulum::new()) as Box<dyn Env>),
        }
    }

    /// The description its checkpoints store (`env_meta`).
    pub fn meta(&self) -> Result<serde_json::Value, TrainError> {
        match self {
            TrainEnv::Nav { env, preset } => Ok(env_meta(env, preset.as_deref())?.to_json()),
            TrainEnv::Pendulum => Ok(serde_json::json!({"env": "Pendulum-v1", "max_episode_steps": 200})),
        }
    }

    /// Writes the whole navigation environment (worlds, teacher, curricula: more than the
    /// checkpoints' `env_meta`, which holds what a deployed policy needs) to `dir/env.toml`,
    /// so a run says what it was trained on. A resumed run whose directory already has
    /// one refuses another environment.
    fn record(&self, dir: &Path, resuming: bool) -> Result<(), TrainError> {
        let TrainEnv::Nav { env, .. } = self else { return Ok(()) };
        let path = dir.join("env.toml");
        let text = toml::to_string(env).expect("a navigation config serialises to TOML");
        if resuming {
            match std::fs::read_to_string(&path) {
                Ok(stored) if stored != text => return Err(TrainError::EnvConfigChanged { path }),
                // A run directory without one (an older binary wrote it) is given one.
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(trinav_core::io::IoError::new("reading", &path, e).into())
                }
                _ => {}
            }
        }
        Ok(trinav_core::io::write_atomic(&path, text.as_bytes())?)
    }

    /// Whether a checkpoint's stored description is this environment's `meta`. A
    /// navigation description is compared as an [`EnvMeta`], so the fields older
    /// checkpoints lack count as their defaults.
    fn is_stored(&self, stored: &serde_json::Value, meta: &serde_json::Value) -> bool {
        match self {
            TrainEnv::Nav { .. } => match (EnvMeta::from_json(stored), EnvMeta::from_json(meta)) {
                (Ok(s), Ok(m)) => s == m,
                _ => false,
            },
            TrainEnv::Pendulum => stored == meta,
        }
    }
}

/// A training run to start, or to resume from a checkpoint, and where it writes.
#[derive(Debug, Clone)]
pub struct TrainRun {
    /// What it trains on.
    pub env: TrainEnv,
    /// PPO settings of a new run (a resumed run keeps its checkpoint's).
    pub ppo: PpoConfig,
    /// `ppo` is the caller's choice, not the preset's: a resume refuses it unless it
    /// equals the checkpoint's settings (default false).
    pub ppo_given: bool,
    /// Seed of everything random (none: 0 for a new run, the checkpoint's on resume; a
    /// resume refuses a different one).
    pub seed: Option<u64>,
    /// Total env steps, at least 1 (none: on resume the checkpoint's run length, else
    /// `default_steps`). Training runs whole updates, so it may end a little past them.
    pub steps: Option<u64>,
    /// Total env steps when neither `steps` nor a checkpoint gives them.
    pub default_steps: u64,
    /// Checkpoint directory to resume from (`OUT/checkpoints/last`).
    pub resume: Option<PathBuf>,
    /// Output directory (`progress.csv`, `checkpoints/`, `config.toml`), locked for the
    /// run (none: no files).
    pub out_dir: Option<PathBuf>,
    /// Evaluate every this many env steps (0: never).
    pub eval_freq: u64,
    /// Episodes per evaluation.
    pub eval_episodes: usize,
    /// Periodic checkpoint every this many env steps (0: only `last` and `best`).
    pub checkpoint_freq: u64,
    /// Show a progress bar (when stderr is a terminal).
    pub progress: bool,
}

impl TrainRun {
    /// A new run of a navigation preset with its settings: its environment and PPO
    /// settings, its long budget, evaluation every [`EVAL_FREQ`] steps over
    /// [`EVAL_EPISODES`] episodes; no output directory.
    pub fn preset(preset: &Preset) -> TrainRun {
        let env = TrainEnv::Nav { env: preset.env.clone(), preset: Some(preset.name.to_string()) };
        TrainRun::new(env, preset.ppo.clone(), preset.long_steps, EVAL_FREQ, EVAL_EPISODES)
    }

    /// The learner's check: Pendulum-v1 with [`PpoConfig::pendulum`], 200,000 steps,
    /// evaluation every 10,000 steps over 10 episodes (docs/ppo.md).
    pub fn pendulum() -> TrainRun {
        TrainRun::new(TrainEnv::Pendulum, PpoConfig::pendulum(), 200_000, 10_000, 10)
    }

    fn new(
        env: TrainEnv,
        ppo: PpoConfig,
        default_steps: u64,
        eval_freq: u64,
        eval_episodes: usize,
    ) -> TrainRun {
        TrainRun {
            env,
            ppo,
            ppo_given: false,
            seed: None,
            steps: None,
            default_steps,
            resume: None,
            out_dir: None,
            eval_freq,
            eval_episodes,
            checkpoint_freq: 0,
            progress: false,
        }
    }

    /// The run of a training preset by name: a navigation preset
    /// ([`crate::presets::PRESET_NAMES`]) or `pendulum`.
    pub fn named(name: &str) -> Option<TrainRun> {
        match name {
            "pendulum" => Some(TrainRun::pendulum()),
            _ => crate::presets::preset(name).map(|p| TrainRun::preset(&p)),
        }
    }

    /// Starts the run: takes the output directory's lock, builds the trainer, or resumes
    /// it refusing a checkpoint of another environment, seed or PPO settings, settles
    /// the run's length and writes `config.toml`.
    pub fn start(self) -> Result<Training, TrainError> {
        self.env.validate()?;
        let meta = self.env.meta()?;
        // One writer per output directory (checkpoints and progress.csv would interleave).
        let lock = self.out_dir.as_deref().map(trinav_core::io::lock_dir).transpose()?;
        let trainer = match &self.resume {
            Some(dir) => self.resumed(dir, &meta)?,
            None => Trainer::new(
                self.ppo.clone(),
                self.env.factory(),
                Some(self.env.factory()),
                self.seed.unwrap_or(0),
            )?,
        };
        let stored_steps = (trainer.total_timesteps() > 0).then(|| trainer.total_timesteps());
        let total = self.steps.or(stored_steps).unwrap_or(self.default_steps);
        if total == 0 {
            return Err(TrainError::NoSteps);
        }
        if let Some(d) = &self.out_dir {
            let path = d.join("config.toml");
            trinav_core::io::write_atomic(&path, trainer.config().to_toml_string().as_bytes())?;
            self.env.record(d, self.resume.is_some())?;
        }
        let opts = TrainOptions {
            total_timesteps: total,
            out_dir: self.out_dir,
            eval_freq: self.eval_freq,
            n_eval_episodes: self.eval_episodes,
            checkpoint_freq: self.checkpoint_freq,
            progress: self.progress,
            env_meta: meta,
        };
        Ok(Training { resumed_at: trainer.num_timesteps(), trainer, opts, _lock: lock })
    }

    /// The trainer of checkpoint `dir`, checked against this run's environment (`meta`),
    /// seed and PPO settings.
    fn resumed(&self, dir: &Path, meta: &serde_json::Value) -> Result<Trainer, TrainError> {
        let (t, stored) = Trainer::resume(dir, self.env.factory(), Some(self.env.factory()))
            .map_err(|source| TrainError::Resume { dir: dir.to_path_buf(), source })?;
        if let Some(given) = self.seed.filter(|s| *s != t.seed()) {
            return Err(TrainError::SeedChanged { dir: dir.to_path_buf(), given, stored: t.seed() });
        }
        if self.ppo_given && *t.config() != self.ppo {
            return Err(TrainError::PpoChanged { dir: dir.to_path_buf() });
        }
        if !self.env.is_stored(&stored, meta) {
            return Err(TrainError::EnvChanged { dir: dir.to_path_buf(), stored, wanted: meta.clone() });
        }
        Ok(t)
    }
}

/// A started run: the trainer, ready to learn until the run's length.
pub struct Training {
    trainer: Trainer,
    opts: TrainOptions,
    resumed_at: u64,
    _lock: Option<DirLock>,
}

impl Training {
    /// The trainer (its config, seed, steps so far).
    pub fn trainer(&self) -> &Trainer {
        &self.trainer
    }

    /// The run's total env steps (asked, or the checkpoint's, or the default).
    pub fn total_timesteps(&self) -> u64 {
        self.opts.total_timesteps
    }

    /// Trains to the end of the run (`Trainer::learn`).
    pub fn learn(self) -> Result<TrainReport, TrainError> {
        self.learn_with(&mut |_| true)
    }

    /// Trains, calling `on_update` after every update as `Trainer::learn_with` does
    /// (false stops early; the run resumes from `checkpoints/last`). The output
    /// directory stays locked until this returns.
    pub fn learn_with(
        mut self,
        on_update: &mut dyn FnMut(&UpdateLog) -> bool,
    ) -> Result<TrainReport, TrainError> {
        let start = Instant::now();
        let summary = self.trainer.learn_with(&self.opts, on_update)?;
        Ok(TrainReport {
            summary,
            asked: self.opts.total_timesteps,
            resumed_at: self.resumed_at,
            update_size: self.trainer.config().rollout_size(),
            seconds: start.elapsed().as_secs_f64(),
        })
    }
}

/// What a finished run did, for its report line.
#[derive(Debug, Clone)]
pub struct TrainReport {
    /// The trainer's summary (every update's statistics, best evaluation, steps).
    pub summary: TrainSummary,
    /// Total env steps the run was asked for.
    pub asked: u64,
    /// Env steps the checkpoint had done (0 for a new run).
    pub resumed_at: u64,
    /// Env steps per update (`n_envs * n_steps`).
    pub update_size: usize,
    /// Wall time of the training (s).
    pub seconds: f64,
}

impl TrainReport {
    /// Env steps this run trained (beyond the checkpoint's).
    pub fn trained(&self) -> u64 {
        self.summary.total_timesteps - self.resumed_at
    }

    /// The last evaluation's mean reward.
    pub fn last_eval(&self) -> Option<f64> {
        self.summary.updates.iter().rev().find_map(|u| u.eval_mean_reward)
    }
}

/// `trained N steps [after the M of the checkpoint] in S s, T in all [(A asked; ...)];
/// best eval B; last eval L`.
impl fmt::Display for TrainReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let eval = |v: Option<f64>| v.map(|v| format!("{v:.1}")).unwrap_or_else(|| "-".into());
        write!(f, "trained {} steps", self.trained())?;
        if self.resumed_at > 0 {
            write!(f, " after the {} of the checkpoint", self.resumed_at)?;
        }
        write!(f, " in {:.1} s, {} in all", self.seconds, self.summary.total_timesteps)?;
        if self.summary.total_timesteps != self.asked {
            write!(f, " ({} asked; training runs whole updates of {} steps)", self.asked, self.update_size)?;
        }
        write!(f, "; best eval {}; last eval {}", eval(self.summary.best_eval), eval(self.last_eval()))
    }
}

/// Why a run could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The environment configuration is invalid.
    #[error(transparent)]
    Config(#[from] trinav_core::ConfigError),
    /// The run would train no steps.
    #[error("steps must be >= 1")]
    NoSteps,
    /// A seed other than the checkpoint's was given for a resumed run.
    #[error("seed {given} cannot change a resumed run: {} was trained with seed {stored}", dir.display())]
    SeedChanged {
        /// The checkpoint.
        dir: PathBuf,
        /// The seed given.
        given: u64,
        /// The checkpoint's seed.
        stored: u64,
    },
    /// PPO settings other than the checkpoint's were given for a resumed run.
    #[error("PPO settings cannot change a resumed run: {} keeps those it was trained with", dir.display())]
    PpoChanged {
        /// The checkpoint.
        dir: PathBuf,
    },
    /// The checkpoint was trained on another environment.
    #[error("checkpoint {} was trained for another environment ({stored}, here {wanted}); refusing to resume", dir.display())]
    EnvChanged {
        /// The checkpoint.
        dir: PathBuf,
        /// Its `env_meta`.
        stored: serde_json::Value,
        /// This run's.
        wanted: serde_json::Value,
    },
    /// A resumed run was given an environment other than the one its directory records.
    #[error("the run was trained on the environment of {} and cannot change it on resume (pass the same --env-config, or train into a new --out)", path.display())]
    EnvConfigChanged {
        /// The run's `env.toml`.
        path: PathBuf,
    },
    /// The checkpoint could not be resumed.
    #[error("resuming from {}", dir.display())]
    Resume {
        /// The checkpoint.
        dir: PathBuf,
        /// Why.
        source: PpoError,
    },
    /// The output directory is in use or cannot be locked.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// A file of the output directory could not be written.
    #[error(transparent)]
    Io(#[from] IoError),
    /// Training failed.
    #[error(transparent)]
    Ppo(#[from] PpoError),
}
