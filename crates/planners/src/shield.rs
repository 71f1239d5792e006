//! Shield: a minimal-intervention safety filter around any planner (beyond the paper).
//!
//! A learned policy's command is a preference, not a guarantee: the failure breakdown
//! shows the policies flying into walls and posts that their beams returned seconds
//! before contact. The shield keeps the inner planner's command whenever the vehicle could
//! still get away afterwards, and changes it as little as it can otherwise. It knows what
//! every sparse planner knows, nothing more: the recent range returns, the pose and the
//! target.
//!
//! Each return is remembered as an isolated point, as the classical planners use them,
//! for `memory_s`. Optionally (`surface_extent_m`, `join_m`) a return is taken as a piece
//! of surface: one that follows a return of the same beam in the previous step by at most
//! `join_m` continues it (the segment between the two, prolonged by `surface_extent_m`),
//! any other is a segment through the point perpendicular to its beam. That keeps off a
//! wall met head-on, whose single returns a turn clears only to run into the rest of it,
//! but on the validation layouts it costs more in clutter than it gains
//! (docs/planners.md), so the default is points.
//!
//! A command `c` is *safe* when, after flying it for one control period, at
//! least one of three escapes (holding `c`, a full left turn, a full right turn),
//! predicted for `lookahead_s` under the yaw-rate lag, keeps at least `clearance_m` from
//! every remembered surface (a prediction that reaches the target's capture disc first
//! counts up to there). A safe inner command is passed through unchanged. Otherwise the
//! shield tries `candidates` yaw rates spread evenly over the bounds and sends the safe one
//! nearest to the inner command (ties: more clearance); if none is safe, the one whose best
//! escape keeps the most clearance. Escapes and not only the held command: at 0.5 m/s and
//! 1 rad/s the tightest turn has a 0.5 m radius, so whether a command is safe depends on
//! whether a turn out is still open after it.
//!
//! The inner planner runs at every step, so its own state (a grid map, a warm start) keeps
//! up while the shield overrides it.

use crate::unicycle::{UnicycleState, YawLag};
use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_positive_at_most, check_range},
    ConfigError, Planner, PlannerInput, Vec2,
};

/// Configuration of [`Shield`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShieldConfig {
    /// Distance from every remembered surface that an escape must keep (m, in [0, 2],
    /// default 0.2: the 0.07 m body radius plus margin for noise and the lag).
    pub clearance_m: f64,
    /// How far a surface is assumed to go on beyond a return: to either side of an isolated
    /// one, perpendicular to its beam, or ahead of one that continues the beam's previous
    /// return (m, in [0, 2], default 0: isolated points, as the classical planners).
    pub surface_extent_m: f64,
    /// Largest distance between a beam's returns in consecutive steps that are taken as
    /// one surface (m, in [0, 2], default 0: never joined).
    pub join_m: f64,
    /// How long each escape is predicted (s, in [0.1, 10], default 1.5: a 90 degree turn
    /// at 1 rad/s with the yaw lag).
    pub lookahead_s: f64,
    /// Yaw rates tried when the inner command is unsafe, spread evenly over the bounds
    /// (in [2, 1001], default 21).
    pub candidates: usize,
    /// Yaw-rate time constant of the prediction (s, in [0, 2], default 0.23, the
    /// `kinematic` model's, measured from the quadrotor model).
    pub yaw_lag_s: f64,
    /// Capture radius of the target (m, in (0, 5], default 0.1 as SPEC 5).
    pub capture_m: f64,
    /// How long a return is remembered (s, in [0, 60], default 20: a wall or post passed
    /// long ago is still there when the flight turns back to it; on the validation layouts
    /// 1 s, 5 s, 10 s and 20 s give 67.8, 70.8, 71.9 and 72.2 % over the five suites, and
    /// longer gives nothing more).
    pub memory_s: f64,
    /// Upper bound on the returns remembered, oldest dropped first (in [1, 4096], default
    /// 1024: the three beams' returns of 20 s at 10 Hz are 600).
    pub max_returns: usize,
}

impl Default for ShieldConfig {
    fn default() -> Self {
        Self {
            clearance_m: 0.2,
            surface_extent_m: 0.0,
            join_m: 0.0,
            lookahead_s: 1.5,
            candidates: 21,
            yaw_lag_s: 0.23,
            capture_m: 0.1,
            memory_s: 20.0,
            max_returns: 1024,
        }
    }
}

impl ShieldConfig {
    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("shield.clearance_m", self.clearance_m, 0.0, 2.0)?;
        check_range("shield.surface_extent_m", self.surface_extent_m, 0.0, 2.0)?;
        check_range("shield.join_m", self.join_m, 0.0, 2.0)?;
        check_range("shield.lookahead_s", self.lookahead_s, 0.1, 10.0)?;
        for (field, v, lo, hi) in [
            ("shield.candidates", self.candidates, 2, 1001),
            ("shield.max_returns", self.max_returns, 1, 4096),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(ConfigError::new(
                    field,
                    format!("{v} is outside the allowed range [{lo}, {hi}]"),
                ));
            }
        }
        check_range("shield.yaw_lag_s", self.yaw_lag_s, 0.0, 2.0)?;
        check_positive_at_most("shield.capture_m", self.capture_m, 5.0)?;
        check_range("shield.memory_s", self.memory_s, 0.0, 60.0)
    }
}

/// One remembered return: the segment from `a` to `b` (m, world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Surface {
    a: Vec2,
    b: Vec2,
    /// Episode time of the return (s).
    t: f64,
}

impl Surface {
    /// Squared distance from (x, y) to the segment.
    fn distance2(&self, x: f64, y: f64) -> f64 {
        let (ex, ey) = (self.b.x - self.a.x, self.b.y - self.a.y);
        let (dx, dy) = (x - self.a.x, y - self.a.y);
        let len2 = ex * ex + ey * ey;
        let f = if len2 > 0.0 { ((dx * ex + dy * ey) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (dx - f * ex).powi(2) + (dy - f * ey).powi(2)
    }
}

/// The shield's filter on its own: it takes a command and the step's input and returns
/// the command to send (a training environment applies it to a policy's actions, as the
/// [`Shield`] wrapper does to a planner's). See the module documentation.
#[derive(Debug, Clone)]
pub struct SafetyFilter {
    cfg: ShieldConfig,
    surfaces: Vec<Surface>,
    /// The surfaces a prediction from the current pose can come within the clearance of
    /// (the rest cannot change any decision, so the rollouts skip them).
    near: Vec<Surface>,
    /// Each beam's return in the previous step (world frame), if it had one.
    previous: Vec<Option<Vec2>>,
    last_t: f64,
    overrides: usize,
    last_was_override: bool,
    /// The last command sent, taken as the current yaw rate of the prediction.
    last_command: f64,
}

impl SafetyFilter {
    /// A filter with nothing remembered, after validating `cfg`.
    pub fn new(cfg: ShieldConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            surfaces: Vec::with_capacity(cfg.max_returns + 8),
            near: Vec::with_capacity(cfg.max_returns + 8),
            previous: Vec::new(),
            last_t: f64::NEG_INFINITY,
            overrides: 0,
            last_was_override: false,
            last_command: 0.0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ShieldConfig {
        &self.cfg
    }

    /// Whether the last command was the filter's (true) or the one it was given (false).
    pub fn last_was_override(&self) -> bool {
        self.last_was_override
    }

    /// Steps overridden since the last reset.
    pub fn overrides(&self) -> usize {
        self.overrides
    }

    /// Forgets every return and the counts; call before each episode.
    pub fn reset(&mut self) {
        self.surfaces.clear();
        self.near.clear();
        self.previous.clear();
        self.last_t = f64::NEG_INFINITY;
        self.overrides = 0;
        self.last_was_override = false;
        self.last_command = 0.0;
    }

    /// The command to send for this step, given the command `r` proposed for it and the
    /// step's input (its readings are remembered).
    pub fn filter(&mut self, input: &PlannerInput<'_>, r: f64) -> f64 {
        self.remember(input);
        self.select_near(input);
        // A non-finite command is passed on as it is: the simulator (or the flight link)
        // refuses it with an error naming the planner, instead of the filter hiding it.
        let keep = !r.is_finite() || self.near.is_empty() || {
            let first = r.clamp(input.r_min, input.r_max);
            self.escape_clearance(input, first) >= self.cfg.clearance_m
        };
        let out = if keep {
            self.last_was_override = false;
            r
        } else {
            self.overrides += 1;
            self.last_was_override = true;
            self.override_command(input, r)
        };
        self.last_command = out;
        out
    }

    /// Of the candidate yaw rates, the safe one nearest to `r` (ties: more clearance), else
    /// the one whose best escape keeps the most clearance.
    fn override_command(&self, input: &PlannerInput<'_>, r: f64) -> f64 {
        let n = self.cfg.candidates;
        let span = input.r_max - input.r_min;
        // (clearance, command)
        let mut nearest_safe: Option<(f64, f64)> = None;
        let mut clearest = (f64::NEG_INFINITY, r.clamp(input.r_min, input.r_max));
        for i in 0..n {
            let c = input.r_min + span * i as f64 / (n - 1) as f64;
            let e = self.escape_clearance(input, c);
            if e > clearest.0 {
                clearest = (e, c);
            }
            if e >= self.cfg.clearance_m {
                let better = nearest_safe.is_none_or(|(be, bc)| {
                    let (d, bd) = ((c - r).abs(), (bc - r).abs());
                    d < bd - 1e-12 || (d <= bd + 1e-12 && e > be)
                });
                if better {
                    nearest_safe = Some((e, c));
                }
            }
        }
        nearest_safe.unwrap_or(clearest).1
    }

    /// Adds this step's returns and forgets those older than the memory (a time that goes
    /// backwards, a new episode without a reset, forgets everything).
    fn remember(&mut self, input: &PlannerInput<'_>) {
        let t = input.t;
        if t < self.last_t {
            self.surfaces.clear();
            self.previous.clear();
        }
        // Returns join only across one control period (a skipped step breaks the trace).
        let consecutive = (t - self.last_t - input.dt).abs() <= 0.5 * input.dt;
        self.last_t = t;
        let horizon = self.cfg.memory_s + 1e-9; // absorbs float error in t
        self.surfaces.retain(|s| t - s.t <= horizon);
        self.previous.resize(input.beams.len(), None);
        let h = self.cfg.surface_extent_m;
        for (i, (beam, reading)) in input.beams.iter().zip(input.ranges).enumerate() {
            let Some(d) = reading.filter(|d| d.is_finite()) else {
                self.previous[i] = None;
                continue;
            };
            let p = input.pose.body_to_world(beam.body_point(d));
            let joined =
                self.previous[i].filter(|q| consecutive && (p - *q).norm() <= self.cfg.join_m && p != *q);
            let (a, b) = match joined {
                Some(q) => (q, p + (p - q) * (h / (p - q).norm())),
                None => {
                    let a = input.pose.yaw + beam.angle;
                    let u = Vec2::new(-a.sin(), a.cos()) * h;
                    (p - u, p + u)
                }
            };
            self.surfaces.push(Surface { a, b, t });
            self.previous[i] = Some(p);
        }
        if self.surfaces.len() > self.cfg.max_returns {
            // Returns are appended in time order, so the oldest are at the front.
            let extra = self.surfaces.len() - self.cfg.max_returns;
            self.surfaces.drain(..extra);
        }
    }

    /// Smallest squared distance from (x, y) to a surface near the vehicle.
    fn nearest2(&self, x: f64, y: f64) -> f64 {
        self.near.iter().map(|s| s.distance2(x, y)).fold(f64::INFINITY, f64::min)
    }

    /// Keeps in `near` the surfaces within reach of any prediction: the path of one
    /// period plus the look-ahead at the commanded speed, plus the clearance. A surface
    /// farther than that is farther than the clearance from every predicted position, so
    /// it can neither make an escape unsafe nor be the nearest of an unsafe one.
    fn select_near(&mut self, input: &PlannerInput<'_>) {
        let steps = (self.cfg.lookahead_s / input.dt).ceil().max(1.0);
        let reach = input.speed.abs() * input.dt * (steps + 1.0) + self.cfg.clearance_m + 1e-9;
        let (x, y) = (input.pose.x, input.pose.y);
        self.near.clear();
        self.near.extend(self.surfaces.iter().filter(|s| s.distance2(x, y) <= reach * reach));
    }

    /// The clearance `first` leaves: fly it for one period, then the best of holding it, a
    /// full left and a full right turn for the look-ahead; the minimum distance to a
    /// surface along the better prediction (up to the target's capture disc, if it gets
    /// there).
    fn escape_clearance(&self, input: &PlannerInput<'_>, first: f64) -> f64 {
        let p = input.pose;
        let lag = YawLag::new(self.cfg.yaw_lag_s, input.dt);
        let steps = (self.cfg.lookahead_s / input.dt).ceil().max(1.0) as usize;
        let capture2 = self.cfg.capture_m * self.cfg.capture_m;
        let reached =
            |s: &UnicycleState| (s.x - input.target.x).powi(2) + (s.y - input.target.y).powi(2) <= capture2;
        let mut s0 = UnicycleState { x: p.x, y: p.y, yaw: p.yaw, r: self.last_command };
        s0.step(first, input.speed, input.dt, lag);
        let start = self.nearest2(s0.x, s0.y);
        if reached(&s0) {
            return start.sqrt();
        }
        let mut best = f64::NEG_INFINITY;
        for c in [first, input.r_max, input.r_min] {
            let mut s = s0;
            let mut d2 = start;
            for _ in 0..steps {
                if d2 <= best {
                    break; // cannot beat an escape already found
                }
                s.step(c, input.speed, input.dt, lag);
                d2 = d2.min(self.nearest2(s.x, s.y));
                if reached(&s) {
                    break;
                }
            }
            best = best.max(d2);
        }
        best.sqrt()
    }
}

/// Safety filter around any planner; see the module documentation.
#[derive(Debug, Clone)]
pub struct Shield<P: Planner> {
    inner: P,
    filter: SafetyFilter,
}

impl<P: Planner> Shield<P> {
    /// Wraps `inner`, after validating `cfg`.
    pub fn new(cfg: ShieldConfig, inner: P) -> Result<Self, ConfigError> {
        Ok(Self { inner, filter: SafetyFilter::new(cfg)? })
    }

    /// The wrapped planner.
    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// The configuration.
    pub fn config(&self) -> &ShieldConfig {
        self.filter.config()
    }

    /// Whether the last command was the shield's (true) or the inner planner's (false).
    pub fn last_was_override(&self) -> bool {
        self.filter.last_was_override()
    }

    /// Steps overridden since the last reset.
    pub fn overrides(&self) -> usize {
        self.filter.overrides()
    }
}

impl<P: Planner> Planner for Shield<P> {
    fn name(&self) -> String {
        format!("{}+shield", self.inner.name())
    }

    fn reset(&mut self) {
        self.filter.reset();
        self.inner.reset();
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        let r = self.inner.plan(input);
        self.filter.filter(input, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::input;
    use trinav_core::{Beam, ConstantPlanner, Pose2, RangeReading};

    /// Readings of the three default beams: front, left, right.
    fn reading(front: RangeReading, left: RangeReading, right: RangeReading) -> Vec<RangeReading> {
        vec![front, left, right]
    }

    #[test]
    fn invalid_config_names_the_field() {
        let bad = |cfg: ShieldConfig| Shield::new(cfg, ConstantPlanner(0.0)).unwrap_err().field;
        assert_eq!(bad(ShieldConfig { clearance_m: -0.1, ..Default::default() }), "shield.clearance_m");
        assert_eq!(
            bad(ShieldConfig { surface_extent_m: 3.0, ..Default::default() }),
            "shield.surface_extent_m"
        );
        assert_eq!(bad(ShieldConfig { lookahead_s: 0.0, ..Default::default() }), "shield.lookahead_s");
        assert_eq!(bad(ShieldConfig { candidates: 1, ..Default::default() }), "shield.candidates");
        assert_eq!(bad(ShieldConfig { max_returns: 0, ..Default::default() }), "shield.max_returns");
        assert_eq!(bad(ShieldConfig { capture_m: 0.0, ..Default::default() }), "shield.capture_m");
        assert_eq!(bad(ShieldConfig { memory_s: -1.0, ..Default::default() }), "shield.memory_s");
    }

    #[test]
    fn passes_the_inner_command_when_nothing_is_seen() {
        let b = Beam::default_three();
        let none = reading(None, None, None);
        let mut s = Shield::new(ShieldConfig::default(), ConstantPlanner(0.7)).unwrap();
        assert_eq!(s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &none, &b)), 0.7);
        assert!(!s.last_was_override());
    }

    #[test]
    fn passes_a_command_that_leaves_a_way_out() {
        // A return 1.5 m ahead, or 0.4 m to the left while turning left: after one step of
        // the command a turn out is still open, so the command stands.
        let b = Beam::default_three();
        let ahead = reading(Some(1.5), None, None);
        let mut s = Shield::new(ShieldConfig::default(), ConstantPlanner(0.0)).unwrap();
        assert_eq!(s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &ahead, &b)), 0.0);
        let left = reading(None, Some(0.4), None);
        let mut s = Shield::new(ShieldConfig::default(), ConstantPlanner(1.0)).unwrap();
        assert_eq!(s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &left, &b)), 1.0);
        assert_eq!(s.overrides(), 0);
    }

    #[test]
    fn turns_away_from_a_side_return_at_a_tenth_of_a_metre() {
        let b = Beam::default_three();
        for (ranges, inner, away) in [
            (reading(None, Some(0.1), None), 0.5, -1.0), // left return, inner turns left
            (reading(None, None, Some(0.1)), -0.5, 1.0), // right return, inner turns right
        ] {
            let mut s = Shield::new(ShieldConfig::default(), ConstantPlanner(inner)).unwrap();
            let r = s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &ranges, &b));
            assert!(s.last_was_override());
            assert!(r * away > 0.0, "inner {inner}: sent {r}, expected a turn toward {away}");
        }
    }

    #[test]
    fn the_override_is_the_safe_command_nearest_the_inner_one() {
        // A return 0.6 m ahead: after one more step straight no turn clears it by 0.2 m,
        // but the turn that does need not be a full one (0.65 m ahead holding is still
        // safe; 0.55 m ahead only a full turn is).
        let b = Beam::default_three();
        let ahead = reading(Some(0.6), None, None);
        let inp = input(0.0, Pose2::new(0.0, 0.0, 0.0), &ahead, &b);
        let mut s = Shield::new(ShieldConfig::default(), ConstantPlanner(0.0)).unwrap();
        let r = s.plan(&inp);
        assert!(s.last_was_override(), "holding straight at a return 0.6 m ahead was let through");
        assert!(r.abs() < 1.0, "a full turn {r} where a smaller one is safe");
        s.filter.last_command = 0.0;
        assert!(s.filter.escape_clearance(&inp, r) >= 0.2);
        for i in 0..21 {
            let c = -1.0 + 0.1 * i as f64;
            if (c - 0.0).abs() < r.abs() - 1e-9 {
                assert!(
                    s.filter.escape_clearance(&inp, c) < 0.2,
                    "candidate {c} was safe and nearer than {r}"
                );
            }
        }
    }

    #[test]
    fn surfaces_keep_off_a_wall_met_head_on_where_points_do_not() {
        // Flying straight at a wall along x = 1.2 with an inner planner that holds 0: with
        // returns taken as surfaces the shielded vehicle, simulated with the prediction's own
        // model, never comes within the body radius (0.07 m) of the wall; with isolated
        // points (the default) a turn that clears them runs into the rest of the wall.
        let b = Beam::default_three();
        let fly = |cfg: ShieldConfig| {
            let mut s = Shield::new(cfg, ConstantPlanner(0.0)).unwrap();
            let lag = YawLag::new(0.23, 0.1);
            let mut st = UnicycleState::default();
            let mut closest = f64::INFINITY;
            for k in 0..60 {
                // Each beam returns the wall within 2 m along its direction.
                let ranges: Vec<RangeReading> = b
                    .iter()
                    .map(|bm| {
                        let (sn, cs) = (st.yaw + bm.angle).sin_cos();
                        let d = (1.2 - st.x) / cs;
                        (cs > 1e-6 && d > 0.0 && d <= 2.0 && (st.y + d * sn).abs() <= 2.0).then_some(d)
                    })
                    .collect();
                let c = s.plan(&input(k as f64 * 0.1, Pose2::new(st.x, st.y, st.yaw), &ranges, &b));
                st.step(c, 0.5, 0.1, lag);
                closest = closest.min(1.2 - st.x);
            }
            (closest, s.overrides())
        };
        let (closest, overrides) =
            fly(ShieldConfig { surface_extent_m: 0.3, join_m: 0.3, ..Default::default() });
        assert!(overrides > 0);
        assert!(closest > 0.07, "came within {closest} m of the wall");
        let (points_only, _) = fly(ShieldConfig::default());
        assert!(
            points_only < 0.07,
            "isolated points kept {points_only} m: the test no longer tells them apart"
        );
    }

    #[test]
    fn returns_expire_and_reset_forgets_them() {
        let b = Beam::default_three();
        let close = reading(None, Some(0.1), None);
        let none = reading(None, None, None);
        let cfg = ShieldConfig { memory_s: 1.0, ..Default::default() };
        let mut s = Shield::new(cfg, ConstantPlanner(1.0)).unwrap();
        s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &close, &b));
        assert_eq!(s.overrides(), 1);
        // Still remembered 0.5 s later (memory 1 s), gone after 1.1 s.
        assert_ne!(s.plan(&input(0.5, Pose2::new(0.0, 0.0, 0.0), &none, &b)), 1.0);
        assert_eq!(s.plan(&input(1.1, Pose2::new(0.0, 0.0, 0.0), &none, &b)), 1.0);
        s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &close, &b));
        s.reset();
        assert_eq!(s.overrides(), 0);
        assert_eq!(s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &none, &b)), 1.0);
    }
}
