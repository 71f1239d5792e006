//! The environment seam: a Gymnasium-like trait every learner environment implements.

/// Result of one environment step (Gymnasium's `reward, terminated, truncated, info`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Reward for this transition (raw, before any normalisation).
    pub reward: f32,
    /// The episode ended in a terminal state of the MDP (no bootstrapping).
    pub terminated: bool,
    /// The episode was cut short (time limit); the learner bootstraps from the terminal
    /// observation's value.
    pub truncated: bool,
    /// Whether the episode reached its goal, when the environment knows (only meaningful
    /// on the last step of an episode; used for `eval/success_rate`).
    pub success: Option<bool>,
}

impl Step {
    /// `terminated || truncated`.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// A continuous-action environment (Gymnasium semantics, no auto-reset: the runner calls
/// [`Env::reset`] after a step reports `terminated` or `truncated`).
///
/// For exact resume from a checkpoint an environment must be deterministic: the same
/// reset seed followed by the same actions yields the same observations and rewards
/// (the trainer restores a mid-episode environment by replaying its actions).
pub trait Env: Send {
    /// Length of the observation vector.
    fn obs_dim(&self) -> usize;
    /// Length of the action vector.
    fn act_dim(&self) -> usize;
    /// Lower action bounds (length `act_dim`); actions are clipped to them before `step`.
    fn action_low(&self) -> Vec<f32>;
    /// Upper action bounds (length `act_dim`).
    fn action_high(&self) -> Vec<f32>;
    /// Starts a new episode from `seed` and writes the first observation into `obs`
    /// (length `obs_dim`).
    fn reset(&mut self, seed: u64, obs: &mut [f32]);
    /// Applies `action` (length `act_dim`, already within bounds) and writes the next
    /// observation into `obs` (the terminal observation when the episode ends).
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step;
    /// The action a teacher gives in the current state (after the last `reset` or
    /// `step`), written into `out` (length `act_dim`); `false` when the environment has
    /// no teacher. Must not change what later steps return: the trainer asks only when it
    /// imitates (`PpoConfig::bc_coef > 0`), and a resumed run replays episodes without
    /// asking.
    fn teacher_action(&mut self, out: &mut [f32]) -> bool {
        let _ = out;
        false
    }
    /// Length of the privileged features the critic sees beside the observation (an
    /// asymmetric actor-critic; 0, the default, for none). The actor, and so a deployed
    /// policy, never sees them.
    fn critic_extra_dim(&self) -> usize {
        0
    }
    /// The privileged features of the current state (after the last `reset` or `step`),
    /// written into `out` (length `critic_extra_dim`). Must not change what later steps
    /// return.
    fn critic_extra(&self, out: &mut [f32]) {
        let _ = out;
    }
    /// How far training has come: the fraction of the asked budget done (0 at the start,
    /// 1 at the end), given to every training env before each rollout, so an env can run
    /// a curriculum; the episodes it starts afterwards may depend on it. Envs that are
    /// never told (evaluation envs) keep their own default. The default ignores it.
    fn set_training_progress(&mut self, frac: f64) {
        let _ = frac;
    }
    /// The environment's mirror symmetry, if it has one (default none): reflecting a
    /// state reflects the best action (a left-right reflection of a navigation task).
    /// Used by the mirror term (`PpoConfig::mirror_coef`).
    fn mirror(&self) -> Option<Mirror> {
        None
    }
    /// States whose best action is known whatever the rest of the task asks (default
    /// none): raw observations with the action a good policy takes there. Used by the
    /// anchor term (`PpoConfig::anchor_coef`); called once when a trainer is built (and
    /// again on resume), so it must depend on the environment's configuration only.
    fn anchors(&self) -> Vec<Anchor> {
        Vec::new()
    }
}

/// A state whose best action is known ([`Env::anchors`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Anchor {
    /// The raw observation (length `obs_dim`).
    pub obs: Vec<f32>,
    /// The action there (length `act_dim`).
    pub action: Vec<f32>,
}

/// A mirror symmetry of an environment's raw observations and actions: the reflection
/// of observation `x` is `x'[i] = obs_sign[i] * x[obs_source[i]]`, that of action `a` is
/// `a'[j] = act_sign[j] * a[j]`. A reflection applied twice is the identity.
#[derive(Debug, Clone, PartialEq)]
pub struct Mirror {
    /// Where each component of the reflected observation comes from.
    pub obs_source: Vec<usize>,
    /// Its sign (+1 or -1).
    pub obs_sign: Vec<f32>,
    /// Each action component's sign under the reflection (+1 or -1).
    pub act_sign: Vec<f32>,
}

impl Mirror {
    /// Checks the sizes, the signs and that the reflection is its own inverse.
    pub fn validate(&self, obs_dim: usize, act_dim: usize) -> Result<(), String> {
        if self.obs_source.len() != obs_dim
            || self.obs_sign.len() != obs_dim
            || self.act_sign.len() != act_dim
        {
            return Err(format!(
                "mirror: {} sources, {} observation signs and {} action signs for {obs_dim} observations and {act_dim} actions",
                self.obs_source.len(),
                self.obs_sign.len(),
                self.act_sign.len()
            ));
        }
        if self.obs_sign.iter().chain(&self.act_sign).any(|s| *s != 1.0 && *s != -1.0) {
            return Err("mirror: every sign must be +1 or -1".into());
        }
        for (i, &k) in self.obs_source.iter().enumerate() {
            if k >= obs_dim || self.obs_source[k] != i || self.obs_sign[k] != self.obs_sign[i] {
                return Err(format!(
                    "mirror: component {i} is not mapped back to itself by a second reflection"
                ));
            }
        }
        Ok(())
    }
}

impl<E: Env + ?Sized> Env for Box<E> {
    fn obs_dim(&self) -> usize {
        (**self).obs_dim()
    }
    fn act_dim(&self) -> usize {
        (**self).act_dim()
    }
    fn action_low(&self) -> Vec<f32> {
        (**self).action_low()
    }
    fn action_high(&self) -> Vec<f32> {
        (**self).action_high()
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        (**self).reset(seed, obs)
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        (**self).step(action, obs)
    }
    fn teacher_action(&mut self, out: &mut [f32]) -> bool {
        (**self).teacher_action(out)
    }
    fn critic_extra_dim(&self) -> usize {
        (**self).critic_extra_dim()
    }
    fn critic_extra(&self, out: &mut [f32]) {
        (**self).critic_extra(out)
    }
    fn set_training_progress(&mut self, frac: f64) {
        (**self).set_training_progress(frac)
    }
    fn mirror(&self) -> Option<Mirror> {
        (**self).mirror()
    }
    fn anchors(&self) -> Vec<Anchor> {
        (**self).anchors()
    }
}

/// Builds environment number `index` (0-based); used for the training envs and the
/// evaluation env. Must be callable from several threads.
pub type EnvFactory = dyn Fn(usize) -> Box<dyn Env> + Send + Sync;
