//! SB3 `PPO.learn`: iterations of rollout and update until the run's length, with the
//! CSV log, evaluations, checkpoints and the progress bar.

use std::path::PathBuf;
use std::time::Instant;

use crate::error::PpoError;
use crate::log::CsvLog;

use super::{normalize_row, Trainer, UpdateLog};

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

impl Trainer {
    /// One iteration: rollout of `n_envs * n_steps` steps, then the update, with the
    /// learning-rate schedule over `total_timesteps`. No files are written.
    pub fn update(&mut self, total_timesteps: u64) -> Result<UpdateLog, PpoError> {
        self.progress.total_timesteps = total_timesteps;
        let done = self.progress.num_timesteps as f64 / total_timesteps.max(1) as f64;
        self.venv.set_training_progress(done.min(1.0));
        self.collect_rollout();
        self.progress.iteration += 1;
        let (ep_rew_mean, ep_len_mean) = self.bookkeeping.episode_means().unzip();
        let mut log = UpdateLog {
            iteration: self.progress.iteration,
            total_timesteps: self.progress.num_timesteps,
            ep_rew_mean,
            ep_len_mean,
            ..Default::default()
        };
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
        let mut hidden = vec![0.0f32; self.model.hidden_dim()];
        let (mut total, mut succ, mut with_info) = (0.0f64, 0usize, 0usize);
        for k in 0..n_episodes {
            let seed = self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(0xE7A1_0000 + k as u64);
            env.reset(seed, &mut raw);
            let mut steps = 0u64;
            hidden.fill(0.0);
            loop {
                normalize_row(&self.cfg, &self.obs_rms, &raw, &mut norm);
                let pa = self.model.split(&self.params).0;
                self.model.actor_step(pa, &norm, 1, &mut hidden, &mut self.eval_actor);
                for j in 0..ad {
                    act[j] = self.eval_actor.output()[j].clamp(low[j], high[j]);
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
        let start = Instant::now();
        let start_steps = self.progress.num_timesteps;
        if self.progress.iteration == 0 {
            self.bookkeeping.next_eval = opts.eval_freq;
            self.bookkeeping.next_checkpoint = opts.checkpoint_freq;
        }
        let mut csv = match &opts.out_dir {
            Some(d) => {
                std::fs::create_dir_all(d.join("checkpoints"))
                    .map_err(|source| PpoError::Io { path: d.clone(), source })?;
                Some(CsvLog::open(&d.join("progress.csv"))?)
            }
            None => None,
        };
        let bar = progress_bar(opts, self.progress.num_timesteps);
        let mut summary = TrainSummary::default();
        while self.progress.num_timesteps < opts.total_timesteps {
            let mut log = self.update(opts.total_timesteps)?;
            let el = start.elapsed().as_secs_f64();
            log.time_elapsed = el;
            log.fps = (self.progress.num_timesteps - start_steps) as f64 / el.max(1e-9);
            let new_best = self.evaluate_if_due(opts, &mut log)?;
            self.save_due_checkpoints(opts, new_best)?;
            if let Some(c) = csv.as_mut() {
                c.write_row(&log.row())?;
            }
            bar.set_position(self.progress.num_timesteps);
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
        summary.best_eval = self.bookkeeping.best_eval;
        summary.total_timesteps = self.progress.num_timesteps;
        Ok(summary)
    }

    /// Evaluates when `eval_freq` steps have passed since the last evaluation, into
    /// `log`; true when it is the best so far.
    fn evaluate_if_due(&mut self, opts: &TrainOptions, log: &mut UpdateLog) -> Result<bool, PpoError> {
        let now = self.progress.num_timesteps;
        if opts.eval_freq == 0 || self.eval_env.is_none() || now < self.bookkeeping.next_eval {
            return Ok(false);
        }
        while self.bookkeeping.next_eval <= now {
            self.bookkeeping.next_eval += opts.eval_freq;
        }
        let (m, s) = self.evaluate(opts.n_eval_episodes)?;
        log.eval_mean_reward = Some(m);
        log.eval_success_rate = s;
        if self.bookkeeping.best_eval.is_none_or(|b| m > b) {
            self.bookkeeping.best_eval = Some(m);
            return Ok(true);
        }
        Ok(false)
    }

    /// Writes `checkpoints/last` after every update, `best` when `new_best`, and
    /// `step-N` every `checkpoint_freq` steps (only with an output directory; the
    /// periodic schedule advances either way).
    fn save_due_checkpoints(&mut self, opts: &TrainOptions, new_best: bool) -> Result<(), PpoError> {
        let now = self.progress.num_timesteps;
        let mut periodic = false;
        if opts.checkpoint_freq > 0 && now >= self.bookkeeping.next_checkpoint {
            while self.bookkeeping.next_checkpoint <= now {
                self.bookkeeping.next_checkpoint += opts.checkpoint_freq;
            }
            periodic = true;
        }
        let Some(d) = &opts.out_dir else { return Ok(()) };
        let ck = d.join("checkpoints");
        if new_best {
            self.save_checkpoint(&ck.join("best"), &opts.env_meta)?;
        }
        if periodic {
            self.save_checkpoint(&ck.join(format!("step-{now}")), &opts.env_meta)?;
        }
        self.save_checkpoint(&ck.join("last"), &opts.env_meta)
    }
}

/// The bar (drawn only when asked for and stderr is a terminal), at `position` steps.
fn progress_bar(opts: &TrainOptions, position: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    let bar = if opts.progress && std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(opts.total_timesteps)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps {per_sec} eta {eta} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_position(position);
    bar
}
