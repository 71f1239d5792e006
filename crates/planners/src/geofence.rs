//! Geofence: a wrapper that keeps any planner inside the workspace (beyond the paper).
//!
//! The workspace boundary is not sensed (SPEC 4) and is in no planner's state, yet leaving
//! it ends an episode as a failure, and on a real vehicle it is the lab's walls or the
//! motion-capture volume. The wrapper always runs the inner planner (so its own state, a
//! grid map or a warm start, keeps up) and passes its command through as long as, after
//! one step of it, a full-rate turn (left or right) would still keep the vehicle inside the
//! workspace shrunk by a margin. Otherwise it overrides with the first of "turn toward the
//! target", "full left", "full right" after which that still holds, or, if none, the one
//! that keeps deepest inside. It needs no sensing: pose and workspace are known (SPEC 4).

use crate::unicycle::{UnicycleState, YawLag};
use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_positive_at_most, check_range},
    ConfigError, GoalPlanner, GoalPlannerConfig, Planner, PlannerInput,
};

/// Configuration of [`Geofence`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeofenceConfig {
    /// Distance from the workspace edge that the predicted path must keep (m, in [0, 5],
    /// default 0.15: twice the 0.07 m body radius, plus a little).
    pub margin_m: f64,
    /// How long the escape turn is predicted (s, in [0.1, 10], default 3.5: a half turn
    /// at 1 rad/s with the yaw lag, enough to head back inside from any heading).
    pub lookahead_s: f64,
    /// Gain of the turn toward the target, r = gain x bearing error, clipped to the
    /// yaw-rate bounds (1/s, in (0, 20], default 2).
    pub gain: f64,
    /// Yaw-rate time constant of the prediction (s, in [0, 2], default 0.23, the
    /// `kinematic` model's, measured from the quadrotor model).
    pub yaw_lag_s: f64,
    /// Capture radius of the target (m, in (0, 5], default 0.1 as SPEC 5): an inner
    /// command whose prediction reaches the target before it leaves the workspace is
    /// passed through even when no turn would keep inside afterwards (targets sit near
    /// the edge: 0.375 m inside in the 5 x 5 suite).
    pub capture_m: f64,
}

impl Default for GeofenceConfig {
    fn default() -> Self {
        Self { margin_m: 0.15, lookahead_s: 3.5, gain: 2.0, yaw_lag_s: 0.23, capture_m: 0.1 }
    }
}

impl GeofenceConfig {
    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("geofence.margin_m", self.margin_m, 0.0, 5.0)?;
        check_range("geofence.lookahead_s", self.lookahead_s, 0.1, 10.0)?;
        check_range("geofence.yaw_lag_s", self.yaw_lag_s, 0.0, 2.0)?;
        check_positive_at_most("geofence.capture_m", self.capture_m, 5.0)?;
        check_positive_at_most("geofence.gain", self.gain, 20.0)?;
        Ok(())
    }
}

/// An axis-aligned rectangle (world frame, m): the workspace the fence keeps to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower x bound.
    pub x_min: f64,
    /// Upper x bound.
    pub x_max: f64,
    /// Lower y bound.
    pub y_min: f64,
    /// Upper y bound.
    pub y_max: f64,
}

impl Rect {
    /// Signed distance of (x, y) to the rectangle's edge: positive inside.
    pub fn depth(&self, x: f64, y: f64) -> f64 {
        (x - self.x_min).min(self.x_max - x).min(y - self.y_min).min(self.y_max - y)
    }
}

/// Geofence wrapper around any planner; see the module documentation.
#[derive(Debug, Clone)]
pub struct Geofence<P: Planner> {
    cfg: GeofenceConfig,
    area: Rect,
    inner: P,
    workspace: Rect,
    /// The "toward the target" command (gain x bearing error, clipped).
    toward: GoalPlanner,
    overrides: usize,
    last_was_override: bool,
    /// The vehicle's yaw rate now as the prediction's lag model has it, advanced after
    /// every command sent: the rate lags the command, and a prediction that started from
    /// the last command would turn sooner than the vehicle can.
    rate: f64,
}

impl<P: Planner> Geofence<P> {
    /// Wraps `inner` to keep it inside `workspace`, after validating `cfg` (the margin
    /// must leave a non-empty area).
    pub fn new(cfg: GeofenceConfig, workspace: Rect, inner: P) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let half = 0.5 * (workspace.x_max - workspace.x_min).min(workspace.y_max - workspace.y_min);
        if half.is_nan() || half <= 0.0 {
            return Err(ConfigError::new("geofence.workspace", format!("{workspace:?} is empty")));
        }
        if cfg.margin_m >= half {
            return Err(ConfigError::new(
                "geofence.margin_m",
                format!(
                    "{} leaves no room in a workspace {:.2} m across (allowed: [0, {half}))",
                    cfg.margin_m,
                    2.0 * half
                ),
            ));
        }
        let m = cfg.margin_m;
        let area = Rect {
            x_min: workspace.x_min + m,
            x_max: workspace.x_max - m,
            y_min: workspace.y_min + m,
            y_max: workspace.y_max - m,
        };
        let toward = GoalPlanner::new(GoalPlannerConfig { gain: cfg.gain })?;
        Ok(Self { cfg, area, inner, workspace, toward, overrides: 0, last_was_override: false, rate: 0.0 })
    }

    /// The wrapped planner.
    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// Whether the last command was the fence's (true) or the inner planner's (false).
    pub fn last_was_override(&self) -> bool {
        self.last_was_override
    }

    /// Steps overridden since the last reset.
    pub fn overrides(&self) -> usize {
        self.overrides
    }

    /// The prediction model: the current state (with the yaw rate the lag model gives),
    /// the yaw lag, and the number of look-ahead steps.
    fn model(&self, input: &PlannerInput<'_>) -> (UnicycleState, YawLag, usize) {
        let p = input.pose;
        let s = UnicycleState { x: p.x, y: p.y, yaw: p.yaw, r: self.rate };
        let steps = (self.cfg.lookahead_s / input.dt).ceil().max(1.0) as usize;
        (s, YawLag::new(self.cfg.yaw_lag_s, input.dt), steps)
    }

    /// How far inside the fenced area the vehicle can stay if it flies command `first`
    /// for one step and then turns at full rate (left or right, whichever keeps deeper)
    /// for the look-ahead: the minimum depth along the better of the two predictions.
    /// Negative means that after `first` no full turn keeps it inside.
    fn escape_depth(&self, input: &PlannerInput<'_>, first: f64) -> f64 {
        let (mut s0, lag, steps) = self.model(input);
        let start = self.area.depth(s0.x, s0.y);
        s0.step(first, input.speed, input.dt, lag);
        let start = start.min(self.area.depth(s0.x, s0.y));
        [input.r_max, input.r_min]
            .iter()
            .map(|&c| {
                let mut s = s0;
                let mut depth = start;
                for _ in 0..steps {
                    s.step(c, input.speed, input.dt, lag);
                    depth = depth.min(self.area.depth(s.x, s.y));
                }
                depth
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Whether holding `r` reaches the target's capture disc within the look-ahead while
    /// still inside the workspace itself.
    fn reaches_target(&self, input: &PlannerInput<'_>, r: f64) -> bool {
        let (mut s, lag, steps) = self.model(input);
        for _ in 0..steps {
            s.step(r, input.speed, input.dt, lag);
            if self.workspace.depth(s.x, s.y) < 0.0 {
                return false;
            }
            if (s.x - input.target.x).hypot(s.y - input.target.y) <= self.cfg.capture_m {
                return true;
            }
        }
        false
    }
}

impl<P: Planner> Planner for Geofence<P> {
    fn name(&self) -> String {
        format!("{}+fence", self.inner.name())
    }

    fn reset(&mut self) {
        self.overrides = 0;
        self.last_was_override = false;
        self.rate = 0.0;
        self.inner.reset();
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        let r = self.inner.plan(input);
        // A non-finite inner command is passed on as it is: the simulator (or the flight
        // link) refuses it with an error naming the planner, instead of the fence hiding it.
        let out = if !r.is_finite() || self.escape_depth(input, r) >= 0.0 || self.reaches_target(input, r) {
            self.last_was_override = false;
            r
        } else {
            // The inner command would leave no way to stay inside: the first of "toward
            // the target", "full left", "full right" that does; else "toward the target" if
            // it gets there inside (a target in a corner leaves no turn out once the
            // vehicle heads for it); else the deepest.
            let toward = self.toward.plan(input);
            let scored = [toward, input.r_max, input.r_min].map(|c| (c, self.escape_depth(input, c)));
            let pick = scored
                .iter()
                .find(|(_, d)| *d >= 0.0)
                .map(|(c, _)| *c)
                .or_else(|| self.reaches_target(input, toward).then_some(toward))
                .unwrap_or_else(|| {
                    // deepest; ties: the first
                    scored.iter().min_by(|a, b| b.1.total_cmp(&a.1)).map_or(toward, |(c, _)| *c)
                });
            self.overrides += 1;
            self.last_was_override = true;
            pick
        };
        if out.is_finite() {
            let lag = YawLag::new(self.cfg.yaw_lag_s, input.dt);
            self.rate = lag.rate_after(self.rate, out.clamp(input.r_min, input.r_max));
        }
        out
    }
}
