//! Vectorised runner: N environments stepped in parallel (rayon), each with its own
//! random stream seeded from `(seed, env index)`; outputs are combined in env order, so
//! results do not depend on the thread count. Environments are reset automatically when
//! an episode ends (the terminal observation is kept separately, as SB3's
//! `infos[i]["terminal_observation"]`).

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::env::{Env, EnvFactory, Step};
use crate::error::PpoError;

/// Serializable position of a ChaCha8 stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RngState {
    /// 32-byte seed, hex.
    pub seed: String,
    /// Stream number.
    pub stream: u64,
    /// Word position (decimal string: u128 does not fit JSON numbers).
    pub word_pos: String,
}

impl RngState {
    /// Captures `rng`.
    pub fn capture(rng: &ChaCha8Rng) -> RngState {
        RngState {
            seed: rng.get_seed().iter().map(|b| format!("{b:02x}")).collect(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }
    /// Rebuilds the generator.
    pub fn restore(&self) -> Result<ChaCha8Rng, String> {
        if self.seed.len() != 64 {
            return Err("rng seed must be 64 hex digits".into());
        }
        let mut seed = [0u8; 32];
        for (i, b) in seed.iter_mut().enumerate() {
            *b = u8::from_str_radix(&self.seed[2 * i..2 * i + 2], 16).map_err(|e| e.to_string())?;
        }
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(self.word_pos.parse::<u128>().map_err(|e| e.to_string())?);
        Ok(rng)
    }
}

/// Per-env state needed to restore a running episode exactly (reset seed + actions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvSlotState {
    /// The env's random stream (action noise and reset seeds).
    pub rng: RngState,
    /// Seed of the current episode's reset.
    pub episode_seed: u64,
    /// Actions applied in the current episode (clipped, row-major).
    pub episode_actions: Vec<f32>,
    /// Raw return of the current episode so far.
    pub episode_return: f64,
    /// Steps of the current episode so far.
    pub episode_len: u64,
    /// The training progress the env was told when the current episode started
    /// ([`Env::set_training_progress`]; absent in checkpoints from before it existed,
    /// whose envs had no curriculum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episode_progress: Option<f64>,
}

/// A finished episode (SB3 `Monitor` info: raw return and length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeInfo {
    /// Sum of raw rewards.
    pub ret: f64,
    /// Steps.
    pub len: u64,
    /// `Step::success` of the last step.
    pub success: Option<bool>,
}

struct Slot {
    env: Box<dyn Env>,
    rng: ChaCha8Rng,
    episode_seed: u64,
    episode_actions: Vec<f32>,
    episode_return: f64,
    episode_len: u64,
    obs: Vec<f32>,
    terminal_obs: Vec<f32>,
    step: Step,
    finished: Option<EpisodeInfo>,
    /// The teacher's action in the current state (valid when `has_label`).
    label: Vec<f32>,
    has_label: bool,
    /// Whether to ask the env's teacher after every reset and step.
    labels_on: bool,
    /// The critic's privileged features of the current state, and of the terminal state
    /// of the episode that just ended (empty when the env has none).
    extra: Vec<f32>,
    terminal_extra: Vec<f32>,
    /// The training progress last given to the env, and the one its current episode
    /// started with (None until the trainer gives one).
    progress: Option<f64>,
    episode_progress: Option<f64>,
}

impl Slot {
    /// Everything asked of the env about its current state besides the observation.
    fn relabel(&mut self) {
        self.has_label = self.labels_on && self.env.teacher_action(&mut self.label);
        if !self.extra.is_empty() {
            self.env.critic_extra(&mut self.extra);
        }
    }
    fn reset(&mut self) {
        self.episode_seed = self.rng.next_u64();
        self.episode_progress = self.progress;
        self.episode_actions.clear();
        self.episode_return = 0.0;
        self.episode_len = 0;
        self.env.reset(self.episode_seed, &mut self.obs);
        self.relabel();
    }
    fn step(&mut self, action: &[f32]) {
        let s = self.env.step(action, &mut self.obs);
        self.episode_actions.extend_from_slice(action);
        self.episode_return += s.reward as f64;
        self.episode_len += 1;
        self.step = s;
        self.finished = None;
        if s.done() {
            self.terminal_obs.copy_from_slice(&self.obs);
            if !self.extra.is_empty() {
                self.env.critic_extra(&mut self.terminal_extra);
            }
            self.finished =
                Some(EpisodeInfo { ret: self.episode_return, len: self.episode_len, success: s.success });
            self.reset();
        } else {
            self.relabel();
        }
    }
}

/// How [`VecEnv`] steps its environments (results are identical in every mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnvParallelism {
    /// Time the first steps serially; use the rayon pool only when an env step costs more
    /// than [`PARALLEL_THRESHOLD_US`] (cheap envs lose more to thread hand-off than they gain).
    Auto,
    /// Always on the rayon pool.
    Always,
    /// Always serially on the calling thread.
    Never,
}

/// Mean env-step cost above which [`EnvParallelism::Auto`] goes parallel (microseconds).
pub const PARALLEL_THRESHOLD_US: f64 = 20.0;
const AUTO_PROBE_CALLS: u32 = 64;

/// N environments with auto-reset.
pub struct VecEnv {
    slots: Vec<Slot>,
    mirror: Option<crate::env::Mirror>,
    obs_dim: usize,
    act_dim: usize,
    extra_dim: usize,
    low: Vec<f32>,
    high: Vec<f32>,
    /// Stepping mode (default [`EnvParallelism::Auto`]).
    pub parallelism: EnvParallelism,
    probe_calls: u32,
    probe_secs: f64,
    auto_parallel: Option<bool>,
}

/// Seed of env `index`'s stream: ChaCha8 seeded with `seed`, stream `index + 1`
/// (stream 0 is the trainer's own).
pub fn env_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(index as u64 + 1);
    r
}

impl VecEnv {
    /// Builds `n` envs with `make_env(i)` and checks they agree on sizes and bounds.
    pub fn new(make_env: &EnvFactory, n: usize, seed: u64) -> Result<VecEnv, PpoError> {
        let mut slots = Vec::with_capacity(n);
        let mut dims = None;
        for i in 0..n {
            let env = make_env(i);
            let d =
                (env.obs_dim(), env.act_dim(), env.action_low(), env.action_high(), env.critic_extra_dim());
            if d.2.len() != d.1
                || d.3.len() != d.1
                || d.2.iter().zip(&d.3).any(|(l, h)| l.partial_cmp(h).is_none_or(|o| o.is_gt()))
            {
                return Err(PpoError::Env(format!(
                    "env {i}: action bounds must have act_dim entries with low <= high"
                )));
            }
            match &dims {
                None => dims = Some(d.clone()),
                Some(d0) if *d0 != d => {
                    return Err(PpoError::Env(format!("env {i} differs from env 0 in sizes or bounds")));
                }
                _ => {}
            }
            slots.push(Slot {
                obs: vec![0.0; d.0],
                terminal_obs: vec![0.0; d.0],
                env,
                rng: env_rng(seed, i),
                episode_seed: 0,
                episode_actions: Vec::new(),
                episode_return: 0.0,
                episode_len: 0,
                step: Step { reward: 0.0, terminated: false, truncated: false, success: None },
                finished: None,
                label: vec![0.0; d.1],
                has_label: false,
                labels_on: false,
                extra: vec![0.0; d.4],
                terminal_extra: vec![0.0; d.4],
                progress: None,
                episode_progress: None,
            });
        }
        let (obs_dim, act_dim, low, high, extra_dim) =
            dims.ok_or_else(|| PpoError::Env("need at least one env".into()))?;
        let mirror = slots[0].env.mirror();
        if let Some(m) = &mirror {
            m.validate(obs_dim, act_dim).map_err(|e| PpoError::Env(format!("env 0: {e}")))?;
        }
        if let Some(i) = slots.iter().position(|s| s.env.mirror() != mirror) {
            return Err(PpoError::Env(format!("env {i} has another mirror symmetry than env 0")));
        }
        Ok(VecEnv {
            slots,
            mirror,
            obs_dim,
            act_dim,
            extra_dim,
            low,
            high,
            parallelism: EnvParallelism::Auto,
            probe_calls: 0,
            probe_secs: 0.0,
            auto_parallel: None,
        })
    }

    /// The envs' mirror symmetry ([`crate::Env::mirror`]), if they have one.
    pub fn mirror(&self) -> Option<&crate::env::Mirror> {
        self.mirror.as_ref()
    }

    /// Env 0's anchors ([`crate::Env::anchors`]; they depend on the configuration only,
    /// which every env shares).
    pub fn anchors(&self) -> Vec<crate::env::Anchor> {
        self.slots[0].env.anchors()
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.slots.len()
    }
    /// Whether there are no envs (never true after `new`).
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }
    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }
    /// Length of the critic's privileged features (0: none).
    pub fn extra_dim(&self) -> usize {
        self.extra_dim
    }
    /// Each env's privileged critic features of its current state, row-major into `out`
    /// (`len * extra_dim`), and of the terminal state for envs whose episode just ended
    /// into `terminal` (other rows untouched).
    pub fn critic_extras(&self, out: &mut [f32], terminal: &mut [f32]) {
        let d = self.extra_dim;
        for (i, s) in self.slots.iter().enumerate() {
            out[i * d..(i + 1) * d].copy_from_slice(&s.extra);
            if s.finished.is_some() {
                terminal[i * d..(i + 1) * d].copy_from_slice(&s.terminal_extra);
            }
        }
    }
    /// Lower action bounds.
    pub fn low(&self) -> &[f32] {
        &self.low
    }
    /// Upper action bounds.
    pub fn high(&self) -> &[f32] {
        &self.high
    }
    /// The random stream of env `i` (used for its action noise).
    pub fn rng_mut(&mut self, i: usize) -> &mut ChaCha8Rng {
        &mut self.slots[i].rng
    }

    /// Resets every env (seeds drawn from each env's stream); writes observations
    /// row-major into `obs`.
    pub fn reset_all(&mut self, obs: &mut [f32]) {
        for (s, o) in self.slots.iter_mut().zip(obs.chunks_exact_mut(self.obs_dim)) {
            s.reset();
            o.copy_from_slice(&s.obs);
        }
    }

    /// Steps every env with its row of `actions` (already clipped); writes the next
    /// observations (after auto-reset) into `obs`, the step results into `steps`, and
    /// for finished episodes the terminal observation into `terminal_obs` and the episode
    /// into `finished[i]`.
    pub fn step(
        &mut self,
        actions: &[f32],
        obs: &mut [f32],
        terminal_obs: &mut [f32],
        steps: &mut [Step],
        finished: &mut [Option<EpisodeInfo>],
    ) {
        let a = self.act_dim;
        let parallel = self.slots.len() > 1
            && match self.parallelism {
                EnvParallelism::Always => true,
                EnvParallelism::Never => false,
                EnvParallelism::Auto => self.auto_parallel == Some(true),
            };
        if parallel {
            self.slots.par_iter_mut().enumerate().for_each(|(i, s)| s.step(&actions[i * a..(i + 1) * a]));
        } else {
            let probe = self.parallelism == EnvParallelism::Auto && self.auto_parallel.is_none();
            let t0 = probe.then(std::time::Instant::now);
            for (i, s) in self.slots.iter_mut().enumerate() {
                s.step(&actions[i * a..(i + 1) * a]);
            }
            if let Some(t0) = t0 {
                self.probe_secs += t0.elapsed().as_secs_f64();
                self.probe_calls += 1;
                if self.probe_calls >= AUTO_PROBE_CALLS {
                    let per_env_us =
                        self.probe_secs * 1e6 / (self.probe_calls as f64 * self.slots.len() as f64);
                    self.auto_parallel = Some(per_env_us > PARALLEL_THRESHOLD_US);
                }
            }
        }
        let d = self.obs_dim;
        for (i, s) in self.slots.iter().enumerate() {
            obs[i * d..(i + 1) * d].copy_from_slice(&s.obs);
            steps[i] = s.step;
            finished[i] = s.finished;
            if s.finished.is_some() {
                terminal_obs[i * d..(i + 1) * d].copy_from_slice(&s.terminal_obs);
            }
        }
    }

    /// Asks every env's teacher for its action after each reset and step from now on
    /// (`on`), or stops asking; the current states are labelled at once.
    pub fn set_labels(&mut self, on: bool) {
        for s in &mut self.slots {
            s.labels_on = on;
            s.relabel();
        }
    }

    /// The teacher's action in each env's current state, row-major into `out`, and
    /// whether there is one into `has` (false when labels are off or the env has no
    /// teacher).
    pub fn labels(&self, out: &mut [f32], has: &mut [bool]) {
        let a = self.act_dim;
        for (i, s) in self.slots.iter().enumerate() {
            out[i * a..(i + 1) * a].copy_from_slice(&s.label);
            has[i] = s.has_label;
        }
    }

    /// Tells every env how far training has come ([`Env::set_training_progress`]).
    pub fn set_training_progress(&mut self, frac: f64) {
        for s in &mut self.slots {
            s.progress = Some(frac);
            s.env.set_training_progress(frac);
        }
    }

    /// Snapshot for checkpoints.
    pub fn save_state(&self) -> Vec<EnvSlotState> {
        self.slots
            .iter()
            .map(|s| EnvSlotState {
                rng: RngState::capture(&s.rng),
                episode_seed: s.episode_seed,
                episode_actions: s.episode_actions.clone(),
                episode_return: s.episode_return,
                episode_len: s.episode_len,
                episode_progress: s.episode_progress,
            })
            .collect()
    }

    /// Restores a snapshot: resets each env with its episode seed and replays its actions
    /// (envs must be deterministic).
    pub fn load_state(&mut self, states: &[EnvSlotState]) -> Result<(), String> {
        if states.len() != self.slots.len() {
            return Err(format!("{} env states for {} envs", states.len(), self.slots.len()));
        }
        let a = self.act_dim;
        for (s, st) in self.slots.iter_mut().zip(states) {
            if st.episode_actions.len() % a != 0 || st.episode_actions.len() / a != st.episode_len as usize {
                return Err("episode_actions length does not match episode_len * act_dim".into());
            }
            s.rng = st.rng.restore()?;
            s.episode_seed = st.episode_seed;
            if let Some(p) = st.episode_progress {
                s.env.set_training_progress(p);
            }
            s.progress = st.episode_progress;
            s.episode_progress = st.episode_progress;
            s.env.reset(st.episode_seed, &mut s.obs);
            for act in st.episode_actions.chunks_exact(a) {
                let r = s.env.step(act, &mut s.obs);
                if r.done() {
                    return Err("replayed episode ended early: env is not deterministic".into());
                }
            }
            s.episode_actions = st.episode_actions.clone();
            s.episode_return = st.episode_return;
            s.episode_len = st.episode_len;
            s.relabel();
        }
        Ok(())
    }
}
