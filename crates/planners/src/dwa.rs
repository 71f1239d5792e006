//! Dynamic Window Approach (Fox, Burgard and Thrun 1997) on range-derived points.
//!
//! The window is the set of yaw rates reachable by the end of one control period under a
//! first-order yaw-rate lag (time constant `yaw_time_constant_s`, an assumption: the
//! planner does not observe the true rate and tracks it from its own commands):
//! `r1 in a r0 + (1 - a) [r_min, r_max]`, `a = exp(-dt / tau)`. Each of `samples` rates in
//! the window is rolled out (the command reaching it, then held) for `horizon_s`, and
//! scored by
//!
//! ```text
//! G = w_heading (1 - |bearing error at the end| / pi)
//!   + w_clearance min(clearance, clearance_cap_m) / clearance_cap_m
//!   + w_progress (d_0 - d_end) / (v T)
//!   - w_smooth |r1 - r0| / (r_max - r_min)
//! ```
//!
//! where clearance is the smallest distance from the rollout to a range-derived point
//! minus `obstacle_radius_m`. A rollout that comes closer than `obstacle_radius_m` to a
//! point is inadmissible; if every rollout is, the one with the largest clearance wins.

use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_positive, check_range},
    wrap_angle, ConfigError, Planner, PlannerInput, Vec2,
};

use crate::{
    hit_memory::{HitMemory, HitMemoryConfig},
    unicycle::{UnicycleState, YawLag},
};

/// Configuration of [`Dwa`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaConfig {
    /// Yaw rates sampled in the window (default 21). Range `[2, 1001]`.
    pub samples: usize,
    /// Rollout length (s, default 2.0). Range `(0, 20]`.
    pub horizon_s: f64,
    /// Assumed yaw-rate time constant that defines the window (s, default 0.23, the vehicle's measured response). Range `[0, 2]`.
    pub yaw_time_constant_s: f64,
    /// Weight of the final heading toward the target (default 1.0).
    pub w_heading: f64,
    /// Weight of the clearance to range-derived points (default 2.0).
    pub w_clearance: f64,
    /// Weight of the progress toward the target (default 1.0).
    pub w_progress: f64,
    /// Weight of the change of yaw rate (default 0.1).
    pub w_smooth: f64,
    /// Distance from a point below which a rollout is inadmissible (m, default 0.3: body
    /// radius 0.07 + margin for the unseen obstacle body behind the point).
    pub obstacle_radius_m: f64,
    /// Clearance above which more clearance earns nothing (m, default 0.5).
    pub clearance_cap_m: f64,
    /// Memory of range-derived points (default: 3.0 s).
    pub memory: HitMemoryConfig,
}

impl Default for DwaConfig {
    fn default() -> Self {
        Self {
            samples: 21,
            horizon_s: 2.0,
            yaw_time_constant_s: 0.23,
            w_heading: 1.0,
            w_clearance: 2.0,
            w_progress: 1.0,
            w_smooth: 0.1,
            obstacle_radius_m: 0.3,
            clearance_cap_m: 0.5,
            memory: HitMemoryConfig { duration_s: 3.0, ..HitMemoryConfig::default() },
        }
    }
}

impl DwaConfig {
    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(2..=1001).contains(&self.samples) {
            return Err(ConfigError::new(
                "dwa.samples",
                format!("{} is outside the allowed range [2, 1001]", self.samples),
            ));
        }
        check_positive("dwa.horizon_s", self.horizon_s)?;
        check_range("dwa.horizon_s", self.horizon_s, 0.0, 20.0)?;
        check_range("dwa.yaw_time_constant_s", self.yaw_time_constant_s, 0.0, 2.0)?;
        for (f, v) in [
            ("dwa.w_heading", self.w_heading),
            ("dwa.w_clearance", self.w_clearance),
            ("dwa.w_progress", self.w_progress),
            ("dwa.w_smooth", self.w_smooth),
        ] {
            check_range(f, v, 0.0, 1e6)?;
        }
        check_range("dwa.obstacle_radius_m", self.obstacle_radius_m, 0.0, 10.0)?;
        check_positive("dwa.clearance_cap_m", self.clearance_cap_m)?;
        check_range("dwa.clearance_cap_m", self.clearance_cap_m, 0.0, 10.0)?;
        self.memory.validate("dwa.memory")
    }
}

/// Dynamic Window Approach over range-derived points.
#[derive(Debug, Clone)]
pub struct Dwa {
    cfg: DwaConfig,
    memory: HitMemory,
    points: Vec<Vec2>,
    r_est: f64,
}

impl Dwa {
    /// Validates `cfg`.
    pub fn new(cfg: DwaConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let memory = HitMemory::new(cfg.memory).map_err(|e| e.within("dwa"))?;
        Ok(Self { cfg, memory, points: Vec::with_capacity(cfg.memory.max_points + 8), r_est: 0.0 })
    }

    /// The configuration.
    pub fn config(&self) -> &DwaConfig {
        &self.cfg
    }
}

impl Planner for Dwa {
    fn name(&self) -> String {
        "dwa".into()
    }

    fn reset(&mut self) {
        self.memory.clear();
        self.r_est = 0.0;
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        self.memory.update(input);
        self.points.clear();
        self.points.extend(self.memory.points().iter().map(|h| h.p));
        let cfg = &self.cfg;
        let (r_min, r_max) = (input.r_min, input.r_max);
        let dt = input.dt;
        let lag = YawLag::new(cfg.yaw_time_constant_s, dt);
        let r0 = self.r_est;
        let (w_lo, w_hi) = (lag.rate_after(r0, r_min), lag.rate_after(r0, r_max));
        let steps = ((cfg.horizon_s / dt).round() as usize).max(1);
        let d0 = (input.target - input.pose.position()).norm();
        let span = (r_max - r_min).max(1e-9);
        let r_obs2 = cfg.obstacle_radius_m * cfg.obstacle_radius_m;

        let mut best: Option<(f64, f64)> = None; // (score, command)
        let mut safest = (f64::NEG_INFINITY, 0.0); // (min distance, command)
        for i in 0..cfg.samples {
            let r1 = w_lo + (w_hi - w_lo) * i as f64 / (cfg.samples - 1) as f64;
            let cmd = if lag.a > 0.0 { ((r1 - lag.a * r0) / (1.0 - lag.a)).clamp(r_min, r_max) } else { r1 };
            let mut s = UnicycleState { x: input.pose.x, y: input.pose.y, yaw: input.pose.yaw, r: r0 };
            let mut min_d2 = f64::INFINITY;
            for k in 0..steps {
                s.step(if k == 0 { cmd } else { r1 }, input.speed, dt, lag);
                for o in &self.points {
                    let d2 = (s.x - o.x).powi(2) + (s.y - o.y).powi(2);
                    min_d2 = min_d2.min(d2);
                }
            }
            let min_d = min_d2.sqrt();
            if min_d > safest.0 {
                safest = (min_d, cmd);
            }
            if min_d2 <= r_obs2 {
                continue;
            }
            let end = Vec2::new(s.x, s.y);
            let bearing = wrap_angle((input.target.y - s.y).atan2(input.target.x - s.x) - s.yaw);
            let heading = 1.0 - bearing.abs() / std::f64::consts::PI;
            let clearance = ((min_d - cfg.obstacle_radius_m).min(cfg.clearance_cap_m)) / cfg.clearance_cap_m;
            let progress = (d0 - (input.target - end).norm()) / (input.speed * steps as f64 * dt).max(1e-9);
            let score = cfg.w_heading * heading + cfg.w_clearance * clearance + cfg.w_progress * progress
                - cfg.w_smooth * (r1 - r0).abs() / span;
            if best.is_none_or(|(b, _)| score > b) {
                best = Some((score, cmd));
            }
        }
        let cmd = best.map_or(safest.1, |(_, c)| c).clamp(r_min, r_max);
        self.r_est = lag.rate_after(self.r_est, cmd);
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_config_names_the_field() {
        let e = Dwa::new(DwaConfig { samples: 1, ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "dwa.samples");
        let e = Dwa::new(DwaConfig { clearance_cap_m: 0.0, ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "dwa.clearance_cap_m");
    }
}
