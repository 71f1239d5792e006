//! The planner seam: one call per control step, pose + ranges + target + time -> yaw rate.

use crate::{
    error::{check_range, ConfigError},
    Beam, Pose2, RangeReading, Shape, Vec2,
};
use serde::{Deserialize, Serialize};

/// Privileged access to the true world, for the oracle planner only (an upper bound).
pub trait WorldOracle: Sync {
    /// Appends every obstacle's true shape at time `t` (s) to `out`.
    fn shapes_at(&self, t: f64, out: &mut Vec<Shape>);

    /// For each of the step's range readings, in beam order, the index (in
    /// [`WorldOracle::shapes_at`] order) of the obstacle it returned from, `None` for no
    /// return; `None` as a whole where the world does not know (the default). The
    /// `oracle-seen` planner reads it to learn what the beams have shown.
    fn range_sources(&self) -> Option<&[Option<usize>]> {
        None
    }
}

/// What a planner sees at one control step.
#[derive(Clone, Copy)]
pub struct PlannerInput<'a> {
    /// Episode time (s) at this step.
    pub t: f64,
    /// Control step index (0-based).
    pub step: usize,
    /// Estimated pose (world frame).
    pub pose: Pose2,
    /// One reading per beam, in `beams` order (m, or no return).
    pub ranges: &'a [RangeReading],
    /// Beam geometry (body frame).
    pub beams: &'a [Beam],
    /// Sensor max range (m).
    pub max_range: f64,
    /// Target position (world frame).
    pub target: Vec2,
    /// Commanded forward speed (m/s).
    pub speed: f64,
    /// Yaw-rate bounds (rad/s).
    pub r_min: f64,
    /// Yaw-rate bounds (rad/s).
    pub r_max: f64,
    /// Control period (s).
    pub dt: f64,
    /// True world, offered to every planner; only the oracle may read it.
    pub oracle: Option<&'a dyn WorldOracle>,
}

/// A navigation planner: returns the yaw-rate command (rad/s) for one control step.
///
/// Implementations keep their own state (a grid map, a warm start) and must be
/// deterministic given their inputs and their own seed.
pub trait Planner: Send {
    /// Short name used in tables and traces.
    fn name(&self) -> String;
    /// Called once before each episode.
    fn reset(&mut self) {}
    /// Yaw-rate command for this step (rad/s). The simulator clips it to [r_min, r_max]
    /// and reports both values; a non-finite command is an error.
    fn plan(&mut self, input: &PlannerInput<'_>) -> f64;
}

/// Commands the same yaw rate at every step, blind: the reference for what a wrapper (the
/// shield, the geofence, S-shape) does on its own, and for open-loop runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantPlanner(pub f64);

impl Planner for ConstantPlanner {
    fn name(&self) -> String {
        format!("constant({})", self.0)
    }
    fn plan(&mut self, _: &PlannerInput<'_>) -> f64 {
        self.0
    }
}

impl<P: Planner + ?Sized> Planner for Box<P> {
    fn name(&self) -> String {
        (**self).name()
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        (**self).plan(input)
    }
}

/// Configuration of [`GoalPlanner`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalPlannerConfig {
    /// Proportional gain on the bearing error (1/s, default 2.0).
    pub gain: f64,
}

impl Default for GoalPlannerConfig {
    fn default() -> Self {
        Self { gain: 2.0 }
    }
}

/// Reference planner: turns toward the target, blind to obstacles.
#[derive(Debug, Clone)]
pub struct GoalPlanner {
    cfg: GoalPlannerConfig,
}

impl GoalPlanner {
    /// Validates the config.
    pub fn new(cfg: GoalPlannerConfig) -> Result<Self, ConfigError> {
        check_range("goal.gain", cfg.gain, 0.0, 100.0)?;
        Ok(Self { cfg })
    }
}

impl Planner for GoalPlanner {
    fn name(&self) -> String {
        "goal".into()
    }
    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        (self.cfg.gain * input.pose.bearing_to(input.target)).clamp(input.r_min, input.r_max)
    }
}
