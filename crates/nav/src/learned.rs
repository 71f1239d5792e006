//! The learned planner: a trained policy with its own grid map, inference only.

use crate::meta::{EnvMeta, MetaError};
use crate::observer::Observer;
use std::path::Path;
use trinav_core::{Beam, Planner, PlannerInput};
use trinav_grid::GridConfig;
use trinav_ppo::Policy;

/// Errors loading a learned planner.
#[derive(Debug, thiserror::Error)]
pub enum LearnedError {
    /// The checkpoint failed to load or validate.
    #[error(transparent)]
    Checkpoint(#[from] trinav_ppo::CheckpointError),
    /// The checkpoint does not fit the environment.
    #[error(transparent)]
    Meta(#[from] MetaError),
    /// The grid configuration stored in the checkpoint is invalid.
    #[error("grid configuration in the checkpoint: {0}")]
    Grid(String),
    /// Another setting stored in the checkpoint is invalid.
    #[error("setting in the checkpoint: {0}")]
    Setting(#[from] trinav_core::ConfigError),
}

/// The previous-command input is the command divided by this (rad/s): the default
/// vehicle's bound, fixed so that training and flight scale it alike.
pub const PREVIOUS_COMMAND_SCALE: f64 = 1.0;

/// Default workspace diagonal (m) when the caller does not set one: the paper's 20 x 20 m
/// training world.
pub const DEFAULT_WORKSPACE_DIAGONAL: f64 = 28.284_271_247_461_9;

/// Runs a trained policy. Holds its own behavior grid map, rebuilt every episode.
#[derive(Debug, Clone)]
pub struct LearnedPlanner {
    name: String,
    policy: Policy,
    meta: EnvMeta,
    observer: Observer,
    obs: Vec<f32>,
    act: [f32; 1],
    started: bool,
    workspace_diagonal: f64,
}

impl LearnedPlanner {
    /// Loads the checkpoint at `path` for a vehicle with `beams` and `max_range`. With
    /// `grid = Some`, also requires that the checkpoint was trained with that grid.
    pub fn load(
        path: &Path,
        name: &str,
        beams: &[Beam],
        max_range: f64,
        grid: Option<&GridConfig>,
    ) -> Result<Self, LearnedError> {
        let policy = Policy::load(path)?;
        Self::from_policy(policy, name, beams, max_range, grid)
    }

    /// Wraps an already loaded policy; validates it as [`LearnedPlanner::load`] does.
    pub fn from_policy(
        policy: Policy,
        name: &str,
        beams: &[Beam],
        max_range: f64,
        grid: Option<&GridConfig>,
    ) -> Result<Self, LearnedError> {
        let meta = EnvMeta::from_json(policy.env_meta())?;
        meta.check(beams, max_range, grid)?;
        // Inference needs only the features; the reward's min / max / argmax pass is skipped.
        let observer = Observer::new(meta.grid.clone(), beams, max_range)
            .map_err(|e| LearnedError::Grid(e.to_string()))?
            .with_grid_stats(false)
            .with_signed_bearing(meta.signed_bearing)
            .with_ranges_after_map(meta.map_with_ranges)
            .with_range_history(meta.range_history)
            .with_previous_command(meta.previous_command, PREVIOUS_COMMAND_SCALE)
            .with_memory_ranges(meta.memory_ranges)?;
        if observer.obs_len() != meta.obs_len || policy.obs_dim() != meta.obs_len {
            return Err(MetaError::Mismatch {
                field: "obs_len".into(),
                found: format!("{} (policy input {})", meta.obs_len, policy.obs_dim()),
                expected: observer.obs_len().to_string(),
            }
            .into());
        }
        if policy.act_dim() != 1 {
            return Err(MetaError::Mismatch {
                field: "act_dim".into(),
                found: policy.act_dim().to_string(),
                expected: "1".into(),
            }
            .into());
        }
        Ok(Self {
            name: name.to_string(),
            obs: vec![0.0; meta.obs_len],
            policy,
            meta,
            observer,
            act: [0.0],
            started: false,
            workspace_diagonal: DEFAULT_WORKSPACE_DIAGONAL,
        })
    }

    /// Sets the workspace diagonal (m) used to scale l (when the checkpoint scales by it).
    pub fn set_workspace_diagonal(&mut self, d: f64) {
        self.workspace_diagonal = d;
    }

    /// The checkpoint's environment description.
    pub fn meta(&self) -> &EnvMeta {
        &self.meta
    }

    /// The planner's observer (grid map), for inspection.
    pub fn observer(&self) -> &Observer {
        &self.observer
    }

    /// The last state vector fed to the policy.
    pub fn last_state(&self) -> &[f32] {
        &self.obs
    }
}

impl Planner for LearnedPlanner {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn reset(&mut self) {
        self.started = false;
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        if !self.started {
            let d0 = (input.target - input.pose.position()).norm();
            let divisor = self.meta.distance_scale.divisor(self.workspace_diagonal, d0);
            self.observer.reset(input.t, input.pose, input.ranges, input.target, divisor, &mut self.obs);
            self.policy.reset();
            self.started = true;
        } else {
            self.observer.observe(input.t, input.pose, input.ranges, input.target, &mut self.obs);
        }
        self.policy.act(&self.obs, &mut self.act);
        let r = self.act[0] as f64;
        self.observer.set_last_command(r.clamp(input.r_min, input.r_max));
        r
    }
}
