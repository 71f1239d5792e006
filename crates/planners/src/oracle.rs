//! Oracle planner: sees every obstacle's true shape and motion (an upper bound).
//!
//! A sampling-based MPC over the true shapes: every candidate is a two-segment yaw-rate
//! sequence (`samples` rates for the first `switch_steps` periods, then `samples` rates
//! for the rest of the `horizon_steps`), rolled out with the unicycle model and checked
//! against the obstacles predicted by [`trinav_core::WorldOracle::shapes_at`] at the time of
//! every rollout step, with the vehicle's body radius plus a margin. Cost of a
//! collision-free candidate:
//!
//! ```text
//! J = |g - p_N| + w_heading |bearing error at p_N| / pi
//!   + w_clearance sum_k dt max(0, clearance_cap_m - clearance_k) / clearance_cap_m
//!   + w_smooth |r_1 - r_prev| / (r_max - r_min)
//! ```
//!
//! A rollout that enters the target's neighbourhood (`goal_radius_m`) stops being scored
//! for distance there (it has arrived). Colliding candidates rank after all free ones, by
//! the time of first contact (later is better). Without an oracle in the input the planner
//! degrades to the same search with no obstacles.

use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_positive, check_range},
    wrap_angle, ConfigError, Planner, PlannerInput, Shape, Vec2,
};

use crate::unicycle::{UnicycleState, YawLag};

/// Configuration of [`Oracle`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OracleConfig {
    /// Vehicle body radius (m, default 0.07, SPEC section 3).
    pub body_radius_m: f64,
    /// Extra clearance required of a candidate (m, default 0.05).
    pub safety_margin_m: f64,
    /// Rollout length in control periods (default 30 = 3 s). Range `[1, 300]`.
    pub horizon_steps: usize,
    /// Periods of the first segment of a candidate (default 8). Range `[1, horizon_steps]`.
    pub switch_steps: usize,
    /// Yaw rates sampled per segment, evenly over `[r_min, r_max]` (default 11). Range `[2, 101]`.
    pub samples: usize,
    /// Yaw-rate time constant of the internal model (s, default 0.23, trinav-sim's kinematic
    /// default). Range `[0, 2]`.
    pub yaw_time_constant_s: f64,
    /// Weight of the final heading error (m, default 0.3).
    pub w_heading: f64,
    /// Weight of low clearance along the rollout (m/s, default 0.5).
    pub w_clearance: f64,
    /// Clearance (beyond body + margin) above which more earns nothing (m, default 0.3).
    pub clearance_cap_m: f64,
    /// Weight of the first-segment change of yaw rate (m, default 0.05).
    pub w_smooth: f64,
    /// Distance to the target treated as arrival inside a rollout (m, default 0.1).
    pub goal_radius_m: f64,
}

impl Default for OracleConfig {
    fn default() -> Self {
        Self {
            body_radius_m: 0.07,
            safety_margin_m: 0.05,
            horizon_steps: 30,
            switch_steps: 8,
            samples: 11,
            yaw_time_constant_s: 0.23,
            w_heading: 0.3,
            w_clearance: 0.5,
            clearance_cap_m: 0.3,
            w_smooth: 0.05,
            goal_radius_m: 0.1,
        }
    }
}

impl OracleConfig {
    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("oracle.body_radius_m", self.body_radius_m, 0.0, 1.0)?;
        check_range("oracle.safety_margin_m", self.safety_margin_m, 0.0, 1.0)?;
        if !(1..=300).contains(&self.horizon_steps) {
            return Err(ConfigError::new(
                "oracle.horizon_steps",
                format!("{} is outside the allowed range [1, 300]", self.horizon_steps),
            ));
        }
        if !(1..=self.horizon_steps).contains(&self.switch_steps) {
            return Err(ConfigError::new(
                "oracle.switch_steps",
                format!("{} is outside the allowed range [1, {}]", self.switch_steps, self.horizon_steps),
            ));
        }
        if !(2..=101).contains(&self.samples) {
            return Err(ConfigError::new(
                "oracle.samples",
                format!("{} is outside the allowed range [2, 101]", self.samples),
            ));
        }
        check_range("oracle.yaw_time_constant_s", self.yaw_time_constant_s, 0.0, 2.0)?;
        check_range("oracle.w_heading", self.w_heading, 0.0, 1e6)?;
        check_range("oracle.w_clearance", self.w_clearance, 0.0, 1e6)?;
        check_positive("oracle.clearance_cap_m", self.clearance_cap_m)?;
        check_range("oracle.clearance_cap_m", self.clearance_cap_m, 0.0, 10.0)?;
        check_range("oracle.w_smooth", self.w_smooth, 0.0, 1e6)?;
        check_range("oracle.goal_radius_m", self.goal_radius_m, 0.0, 10.0)
    }
}

/// The privileged planner over the true world.
#[derive(Debug, Clone)]
pub struct Oracle {
    cfg: OracleConfig,
    /// Predicted shapes, flattened: shapes of step k are `shapes[offsets[k]..offsets[k+1]]`.
    shapes: Vec<Shape>,
    offsets: Vec<usize>,
    r_prev: f64,
    r_est: f64,
}

impl Oracle {
    /// Validates `cfg`.
    pub fn new(cfg: OracleConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            shapes: Vec::with_capacity(64 * cfg.horizon_steps),
            offsets: Vec::with_capacity(cfg.horizon_steps + 1),
            r_prev: 0.0,
            r_est: 0.0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &OracleConfig {
        &self.cfg
    }
}

impl Planner for Oracle {
    fn name(&self) -> String {
        "oracle".into()
    }

    fn reset(&mut self) {
        self.r_prev = 0.0;
        self.r_est = 0.0;
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        let cmd = self.choose(input);
        self.commit(cmd, input.dt);
        cmd
    }
}

impl Oracle {
    /// The command the oracle would give now, without advancing its own state (the last
    /// command and the yaw-rate estimate of its internal model). A teacher labelling the
    /// states another controller drives calls this, then [`Oracle::commit`] with the
    /// command that was actually applied, so its model tracks the real vehicle.
    pub fn choose(&mut self, input: &PlannerInput<'_>) -> f64 {
        let cfg = self.cfg;
        let dt = input.dt;
        self.gather_shapes(input);
        let (r_min, r_max) = (input.r_min, input.r_max);
        let span = (r_max - r_min).max(1e-9);
        let lag = YawLag::new(cfg.yaw_time_constant_s, dt);
        let rate = |i: usize| r_min + span * i as f64 / (cfg.samples - 1) as f64;

        // (collided, time of contact or cost) ranked lexicographically.
        let mut best = (true, f64::NEG_INFINITY, f64::INFINITY, 0.0f64);
        for i in 0..cfg.samples {
            let r1 = rate(i);
            for j in 0..cfg.samples {
                let cand = self.rollout(input, (r1, rate(j)), lag, span);
                let better = match (cand.0, best.0) {
                    (false, true) => true,
                    (true, false) => false,
                    (false, false) => cand.2 < best.2,
                    (true, true) => cand.1 > best.1,
                };
                if better {
                    best = cand;
                }
            }
        }
        best.3.clamp(r_min, r_max)
    }

    /// The shapes at the end of every rollout step (t + (k + 1) dt), step k's from
    /// `offsets[k]` to `offsets[k + 1]`.
    fn gather_shapes(&mut self, input: &PlannerInput<'_>) {
        let cfg = self.cfg;
        let n = cfg.horizon_steps;
        let dt = input.dt;
        self.shapes.clear();
        self.offsets.clear();
        self.offsets.push(0);
        // Keep only shapes the vehicle can reach by step k (it moves at most v (k+1) dt);
        // the clearance term sees up to `clearance_cap_m` beyond contact.
        let p0 = input.pose.position();
        let reach0 = cfg.body_radius_m + cfg.safety_margin_m + cfg.clearance_cap_m + 1e-6;
        for k in 0..n {
            if let Some(w) = input.oracle {
                let start = self.shapes.len();
                w.shapes_at(input.t + (k + 1) as f64 * dt, &mut self.shapes);
                let reach = reach0 + input.speed.abs() * (k + 1) as f64 * dt;
                let mut keep = start;
                for i in start..self.shapes.len() {
                    if self.shapes[i].surface_distance(p0) <= reach {
                        self.shapes.swap(keep, i);
                        keep += 1;
                    }
                }
                self.shapes.truncate(keep);
            }
            self.offsets.push(self.shapes.len());
        }
    }

    /// Flies the internal model under `r1` for the first `switch_steps`, then `r2`: the
    /// candidate (collided, step of contact, cost, first command) for [`Oracle::choose`].
    fn rollout(
        &self,
        input: &PlannerInput<'_>,
        (r1, r2): (f64, f64),
        lag: YawLag,
        span: f64,
    ) -> (bool, f64, f64, f64) {
        let cfg = self.cfg;
        let n = cfg.horizon_steps;
        let dt = input.dt;
        let safe = cfg.body_radius_m + cfg.safety_margin_m;
        let mut s = UnicycleState { x: input.pose.x, y: input.pose.y, yaw: input.pose.yaw, r: self.r_est };
        let mut contact: Option<usize> = None;
        let mut low_clear = 0.0;
        let mut arrived = false;
        // Closest approach to the target along the rollout: among rollouts that
        // reach the capture disc, the one aiming nearest its centre wins, which
        // leaves room for a vehicle whose response differs from the internal model.
        let mut closest = f64::INFINITY;
        for k in 0..n {
            if arrived {
                break;
            }
            s.step(if k < cfg.switch_steps { r1 } else { r2 }, input.speed, dt, lag);
            let p = Vec2::new(s.x, s.y);
            let mut clear = f64::INFINITY;
            for sh in &self.shapes[self.offsets[k]..self.offsets[k + 1]] {
                clear = clear.min(sh.surface_distance(p));
            }
            if clear < safe {
                contact = Some(k);
                break;
            }
            low_clear += dt * (cfg.clearance_cap_m - (clear - safe)).max(0.0) / cfg.clearance_cap_m;
            let d_target = (input.target - p).norm();
            closest = closest.min(d_target);
            if d_target < cfg.goal_radius_m {
                arrived = true;
            }
        }
        match contact {
            Some(k) => (true, k as f64, f64::INFINITY, r1),
            None => {
                let p = Vec2::new(s.x, s.y);
                let dist = if arrived { closest } else { (input.target - p).norm() };
                let bearing = if arrived {
                    0.0
                } else {
                    wrap_angle((input.target.y - s.y).atan2(input.target.x - s.x) - s.yaw)
                };
                let cost = dist
                    + cfg.w_heading * bearing.abs() / std::f64::consts::PI
                    + cfg.w_clearance * low_clear
                    + cfg.w_smooth * (r1 - self.r_prev).abs() / span;
                (false, 0.0, cost, r1)
            }
        }
    }

    /// Records `cmd` (rad/s, already clipped) as the command applied for the next period
    /// of `dt` seconds.
    pub fn commit(&mut self, cmd: f64, dt: f64) {
        let lag = YawLag::new(self.cfg.yaw_time_constant_s, dt);
        self.r_prev = cmd;
        self.r_est = lag.rate_after(self.r_est, cmd);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_config_names_the_field() {
        let e = Oracle::new(OracleConfig { switch_steps: 0, ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "oracle.switch_steps");
    }
}
