//! Shield: a minimal-intervention safety filter around any planner (beyond the paper).
//!
//! A learned policy's command is a preference, not a guarantee: the failure breakdown
//! shows the policies flying into walls and posts that their beams returned seconds
//! before contact. The shield keeps the inner planner's command whenever the vehicle could
//! still get away afterwards, and changes it as little as it can otherwise. It knows what
//! every sparse planner knows, nothing more: the recent range returns, the pose and the
//! target.
//!
//! The returns are remembered as isolated points, as the classical planners use them
//! ([`HitMemory`]), for `memory.duration_s`. (Taking each return as a short piece of
//! surface instead keeps off a wall met head-on, but on the validation layouts it cost more
//! in clutter than it gained: docs/planners.md.)
//!
//! A command `c` is *safe* when, after flying it for one control period, at
//! least one of three escapes (holding `c`, a full left turn, a full right turn),
//! predicted for `lookahead_s` under the yaw-rate lag, keeps at least `clearance_m` from
//! every remembered return (a prediction that reaches the target's capture disc first
//! counts up to there). A safe inner command is passed through unchanged. Otherwise the
//! shield tries `candidates` yaw rates spread evenly over the bounds and sends the safe one
//! nearest to the inner command (ties: more clearance); if none is safe, the one whose best
//! escape keeps the most clearance. Escapes and not only the held command: at 0.5 m/s and
//! 1 rad/s the tightest turn has a 0.5 m radius, so whether a command is safe depends on
//! whether a turn out is still open after it.
//!
//! The inner planner runs at every step, so its own state (a grid map, a warm start) keeps
//! up while the shield overrides it.

use crate::fixed_returns::{FixedReturns, FixedRules};
use crate::hit_memory::{HitMemory, HitMemoryConfig};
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
    /// Distance from every remembered return that an escape must keep (m, in [0, 2],
    /// default 0.2: the 0.07 m body radius plus margin for noise and the lag).
    pub clearance_m: f64,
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
    /// The remembered returns (default: 20 s, up to 1,024 points, none merged). 20 s: a
    /// wall or post passed long ago is still there when the flight turns back to it; on the
    /// validation layouts 1 s, 5 s, 10 s and 20 s give 67.8, 70.8, 71.9 and 72.2 % over the
    /// five suites, and longer gives nothing more. 1,024: the three beams' returns of 20 s
    /// at 10 Hz are 600.
    pub memory: HitMemoryConfig,
    /// Speed at which a remembered return may be moving (m/s, in [0, 2], default 0: every
    /// return is taken as fixed). Above 0 a return's clearance grows by this speed times
    /// its age at each predicted instant (its age now plus the time ahead), up to
    /// `mover_cap_s` of growth: a mover seen a second ago may be 0.35 m closer now and
    /// closer still by the end of an escape.
    pub mover_speed_mps: f64,
    /// The longest the growth goes on (s, in [0, 30], default 2): older returns keep the
    /// clearance of `mover_speed_mps` x `mover_cap_s` on top of `clearance_m`.
    pub mover_cap_s: f64,
    /// A straight run of one beam's returns across the beam at least this long is a
    /// wall's: its returns do not grow (with `mover_speed_mps > 0`) and, while the beam
    /// sweeps it, it is taken to go on (`fixed_wall_extend_m`) (m, in [0, 5], default 0.5;
    /// 0: no return is taken as a wall). See [`crate::fixed_returns`].
    pub fixed_wall_span_m: f64,
    /// With growth on, a return within `fixed_tolerance_m` of one at least this much older
    /// was seen again in place and does not grow (s, in [0, 20], default 0: off).
    pub fixed_reobserve_s: f64,
    /// How far a wall's returns may stray from its run's chord, and a return from its
    /// sighting again in place (m, in [0, 0.5], default 0.06: three times the range noise).
    pub fixed_tolerance_m: f64,
    /// While a beam sweeps a wall (a run as `fixed_wall_span_m` has it, continued this
    /// step), the wall is taken to go on this far past the beam's newest return, the way
    /// the run grows (m, in [0, 5], default 1; 0: only returns count). A path bending into
    /// the wall is then kept off before it meets wall that no beam has returned; when the
    /// beam runs off the wall's end the run ends and so does the extension. On the
    /// validation layouts it gains 3.6 points among walls and changes nothing where there
    /// are none (docs/planners.md, "Walls that go on"). Needs `fixed_wall_span_m > 0`.
    pub fixed_wall_extend_m: f64,
}

impl Default for ShieldConfig {
    fn default() -> Self {
        Self {
            clearance_m: 0.2,
            lookahead_s: 1.5,
            candidates: 21,
            yaw_lag_s: 0.23,
            capture_m: 0.1,
            memory: HitMemoryConfig { duration_s: 20.0, max_points: 1024, merge_distance_m: 0.0 },
            mover_speed_mps: 0.0,
            mover_cap_s: 2.0,
            fixed_wall_span_m: 0.5,
            fixed_reobserve_s: 0.0,
            fixed_tolerance_m: 0.06,
            fixed_wall_extend_m: 1.0,
        }
    }
}

impl ShieldConfig {
    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("shield.clearance_m", self.clearance_m, 0.0, 2.0)?;
        check_range("shield.lookahead_s", self.lookahead_s, 0.1, 10.0)?;
        if !(2..=1001).contains(&self.candidates) {
            return Err(ConfigError::new(
                "shield.candidates",
                format!("{} is outside the allowed range [2, 1001]", self.candidates),
            ));
        }
        check_range("shield.yaw_lag_s", self.yaw_lag_s, 0.0, 2.0)?;
        check_positive_at_most("shield.capture_m", self.capture_m, 5.0)?;
        check_range("shield.mover_speed_mps", self.mover_speed_mps, 0.0, 2.0)?;
        check_range("shield.mover_cap_s", self.mover_cap_s, 0.0, 30.0)?;
        check_range("shield.fixed_wall_span_m", self.fixed_wall_span_m, 0.0, 5.0)?;
        check_range("shield.fixed_reobserve_s", self.fixed_reobserve_s, 0.0, 20.0)?;
        check_range("shield.fixed_tolerance_m", self.fixed_tolerance_m, 0.0, 0.5)?;
        check_range("shield.fixed_wall_extend_m", self.fixed_wall_extend_m, 0.0, 5.0)?;
        if self.fixed_wall_extend_m > 0.0 && self.fixed_wall_span_m == 0.0 {
            return Err(ConfigError::new(
                "shield.fixed_wall_extend_m",
                "needs shield.fixed_wall_span_m > 0 (the runs that are walls)".to_string(),
            ));
        }
        self.memory.validate("shield.memory")
    }
}

/// The rules `cfg` needs: which returns are fixed only matters to the growth, and the
/// walls being swept only to the growth and the extension; a rule nothing reads is off.
fn fixed_rules(cfg: &ShieldConfig) -> FixedRules {
    let growth = cfg.mover_speed_mps > 0.0;
    let walls = growth || cfg.fixed_wall_extend_m > 0.0;
    FixedRules {
        wall_span_m: if walls { cfg.fixed_wall_span_m } else { 0.0 },
        reobserve_s: if growth { cfg.fixed_reobserve_s } else { 0.0 },
        tolerance_m: cfg.fixed_tolerance_m,
        mark: growth,
    }
}

/// Spacing of the points that stand for a wall's extension (m): a quarter of the default
/// clearance, so the distance to the extension is the distance to the segment within 3 mm.
const WALL_EXTEND_STEP_M: f64 = 0.05;

/// The shield's filter on its own: it takes a command and the step's input and returns
/// the command to send (a training environment applies it to a policy's actions, as the
/// [`Shield`] wrapper does to a planner's). See the module documentation.
#[derive(Debug, Clone)]
pub struct SafetyFilter {
    cfg: ShieldConfig,
    memory: HitMemory,
    /// Which remembered returns do not grow (walls, returns seen again in place).
    fixed: FixedReturns,
    /// The remembered returns a prediction from the current pose can come within the
    /// clearance of (the rest cannot change any decision, so the rollouts skip them), each
    /// with its age and how long it may grow (s; 0 for a fixed return).
    near: Vec<(Vec2, f64, f64)>,
    overrides: usize,
    last_was_override: bool,
    /// The vehicle's yaw rate now as the prediction's lag model has it, advanced after
    /// every command sent: the rate lags the command, and a prediction that started from
    /// the last command would turn sooner than the vehicle can.
    rate: f64,
}

impl SafetyFilter {
    /// A filter with nothing remembered, after validating `cfg`.
    pub fn new(cfg: ShieldConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            memory: HitMemory::new(cfg.memory).map_err(|e| e.within("shield"))?,
            fixed: FixedReturns::new(fixed_rules(&cfg)),
            near: Vec::with_capacity(cfg.memory.max_points + 8),
            overrides: 0,
            last_was_override: false,
            rate: 0.0,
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
        self.memory.clear();
        self.fixed.clear();
        self.near.clear();
        self.overrides = 0;
        self.last_was_override = false;
        self.rate = 0.0;
    }

    /// The command to send for this step, given the command `r` proposed for it and the
    /// step's input (its readings are remembered).
    pub fn filter(&mut self, input: &PlannerInput<'_>, r: f64) -> f64 {
        self.memory.update(input);
        self.fixed.observe(input.t, input.dt, input.pose.yaw, input.beams, self.memory.points());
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
        if out.is_finite() {
            let lag = YawLag::new(self.cfg.yaw_lag_s, input.dt);
            self.rate = lag.rate_after(self.rate, out.clamp(input.r_min, input.r_max));
        }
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

    /// Smallest distance from (x, y) to a remembered return near the vehicle, `ahead` s
    /// from now, less each return's growth (`mover_speed_mps`).
    fn nearest(&self, x: f64, y: f64, ahead: f64) -> f64 {
        let v = self.cfg.mover_speed_mps;
        if v == 0.0 {
            // Fixed returns: one square root, of the smallest squared distance.
            let d2 = self.near.iter().map(|(o, _, _)| (x - o.x).powi(2) + (y - o.y).powi(2));
            return d2.fold(f64::INFINITY, f64::min).sqrt();
        }
        self.near
            .iter()
            .map(|(o, age, cap)| ((x - o.x).powi(2) + (y - o.y).powi(2)).sqrt() - v * (age + ahead).min(*cap))
            .fold(f64::INFINITY, f64::min)
    }

    /// Keeps in `near` the returns within reach of any prediction: the path of one period
    /// plus the look-ahead at the commanded speed, plus the clearance. A return farther
    /// than that is farther than the clearance from every predicted position, so it can
    /// neither make an escape unsafe nor be the nearest of an unsafe one.
    fn select_near(&mut self, input: &PlannerInput<'_>) {
        let steps = (self.cfg.lookahead_s / input.dt).ceil().max(1.0);
        let growth = self.cfg.mover_speed_mps * self.cfg.mover_cap_s;
        let reach = input.speed.abs() * input.dt * (steps + 1.0) + self.cfg.clearance_m + growth + 1e-9;
        let p = input.pose.position();
        let cap = self.cfg.mover_cap_s;
        // Which returns are fixed matters only to the growth.
        let growth_on = self.cfg.mover_speed_mps > 0.0;
        let fixed = &self.fixed;
        self.near.clear();
        self.near.extend(self.memory.points().iter().filter(|h| (h.p - p).norm2() <= reach * reach).map(
            |h| (h.p, (input.t - h.t).max(0.0), if growth_on && fixed.is_fixed(h) { 0.0 } else { cap }),
        ));
        let extend = self.cfg.fixed_wall_extend_m;
        if extend > 0.0 {
            let n = (extend / WALL_EXTEND_STEP_M).ceil() as usize;
            for (last, dir) in self.fixed.sweeping(input.t) {
                for k in 1..=n {
                    let d = (k as f64 * WALL_EXTEND_STEP_M).min(extend);
                    let q = last + dir * d;
                    if (q - p).norm2() <= reach * reach {
                        self.near.push((q, 0.0, 0.0));
                    }
                }
            }
        }
    }

    /// The clearance `first` leaves: fly it for one period, then the best of holding it, a
    /// full left and a full right turn for the look-ahead; the minimum distance to a
    /// return along the better prediction (up to the target's capture disc, if it gets
    /// there).
    fn escape_clearance(&self, input: &PlannerInput<'_>, first: f64) -> f64 {
        let p = input.pose;
        let lag = YawLag::new(self.cfg.yaw_lag_s, input.dt);
        let steps = (self.cfg.lookahead_s / input.dt).ceil().max(1.0) as usize;
        let capture2 = self.cfg.capture_m * self.cfg.capture_m;
        let reached =
            |s: &UnicycleState| (s.x - input.target.x).powi(2) + (s.y - input.target.y).powi(2) <= capture2;
        let mut s0 = UnicycleState { x: p.x, y: p.y, yaw: p.yaw, r: self.rate };
        s0.step(first, input.speed, input.dt, lag);
        let start = self.nearest(s0.x, s0.y, input.dt);
        if reached(&s0) {
            return start;
        }
        let mut best = f64::NEG_INFINITY;
        for c in [first, input.r_max, input.r_min] {
            let mut s = s0;
            let mut d = start;
            for k in 0..steps {
                if d <= best {
                    break; // cannot beat an escape already found
                }
                s.step(c, input.speed, input.dt, lag);
                d = d.min(self.nearest(s.x, s.y, (k + 2) as f64 * input.dt));
                if reached(&s) {
                    break;
                }
            }
            best = best.max(d);
        }
        best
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

    /// The shield on its returns alone: no wall rules, no extension.
    fn points() -> ShieldConfig {
        ShieldConfig { fixed_wall_span_m: 0.0, fixed_wall_extend_m: 0.0, ..Default::default() }
    }

    /// Readings of the three default beams: front, left, right.
    fn reading(front: RangeReading, left: RangeReading, right: RangeReading) -> Vec<RangeReading> {
        vec![front, left, right]
    }

    #[test]
    fn invalid_config_names_the_field() {
        let bad = |cfg: ShieldConfig| Shield::new(cfg, ConstantPlanner(0.0)).unwrap_err().field;
        assert_eq!(bad(ShieldConfig { clearance_m: -0.1, ..Default::default() }), "shield.clearance_m");
        assert_eq!(bad(ShieldConfig { lookahead_s: 0.0, ..Default::default() }), "shield.lookahead_s");
        assert_eq!(bad(ShieldConfig { candidates: 1, ..Default::default() }), "shield.candidates");
        let memory = HitMemoryConfig { max_points: 0, ..ShieldConfig::default().memory };
        assert_eq!(bad(ShieldConfig { memory, ..Default::default() }), "shield.memory.max_points");
        assert_eq!(bad(ShieldConfig { capture_m: 0.0, ..Default::default() }), "shield.capture_m");
        let memory = HitMemoryConfig { duration_s: -1.0, ..ShieldConfig::default().memory };
        assert_eq!(bad(ShieldConfig { memory, ..Default::default() }), "shield.memory.duration_s");
        assert_eq!(
            bad(ShieldConfig { mover_speed_mps: -0.1, ..Default::default() }),
            "shield.mover_speed_mps"
        );
        assert_eq!(bad(ShieldConfig { mover_cap_s: f64::NAN, ..Default::default() }), "shield.mover_cap_s");
        assert_eq!(
            bad(ShieldConfig { fixed_wall_span_m: 6.0, ..Default::default() }),
            "shield.fixed_wall_span_m"
        );
        assert_eq!(
            bad(ShieldConfig { fixed_reobserve_s: -1.0, ..Default::default() }),
            "shield.fixed_reobserve_s"
        );
        assert_eq!(
            bad(ShieldConfig { fixed_tolerance_m: 0.6, ..Default::default() }),
            "shield.fixed_tolerance_m"
        );
        assert_eq!(
            bad(ShieldConfig { fixed_wall_extend_m: 5.5, ..Default::default() }),
            "shield.fixed_wall_extend_m"
        );
        // The extension needs the runs that are walls.
        assert_eq!(
            bad(ShieldConfig { fixed_wall_span_m: 0.0, ..Default::default() }),
            "shield.fixed_wall_extend_m"
        );
    }

    #[test]
    fn a_return_that_may_move_needs_more_room_the_older_it_is() {
        // A return 1.5 m ahead leaves holding straight a way out if it stays put (the
        // test above). Taken as moving at 0.5 m/s, a second old (seen at t = 0, flown
        // past at t = 1 with nothing seen since), it may already be 0.5 m nearer and
        // nearer still by the end of the escape: holding straight is overridden.
        let b = Beam::default_three();
        let ahead = reading(Some(1.5), None, None);
        let none = reading(None, None, None);
        let fixed = ShieldConfig::default();
        let moving = ShieldConfig { mover_speed_mps: 0.5, mover_cap_s: 4.0, ..fixed };
        let run = |cfg: ShieldConfig| {
            let mut s = Shield::new(cfg, ConstantPlanner(0.0)).unwrap();
            s.plan(&input(0.0, Pose2::new(0.0, 0.0, 0.0), &ahead, &b));
            let r = s.plan(&input(1.0, Pose2::new(0.3, 0.0, 0.0), &none, &b));
            (r, s.last_was_override())
        };
        assert_eq!(run(fixed), (0.0, false));
        let (r, overridden) = run(moving);
        assert!(overridden && r != 0.0, "a possibly moving return 1.2 m ahead did not turn it ({r})");
        // With no growth time, the moving return is a fixed one.
        assert_eq!(run(ShieldConfig { mover_cap_s: 0.0, ..moving }), (0.0, false));
    }

    #[test]
    fn a_wall_known_fixed_does_not_grow() {
        // 1.5 s along a wall 0.45 m to the left (a straight run of left-beam returns), then
        // past its end the inner planner turns left. Grown by 0.5 m/s, the wall's returns
        // soon need more room than holding straight leaves and the shield turns right; taken
        // as a wall's once the run is 0.5 m long, they keep 0.2 m and the commands stand.
        let b = Beam::default_three();
        let moving = ShieldConfig { mover_speed_mps: 0.5, mover_cap_s: 2.0, ..points() };
        let walls = ShieldConfig { fixed_wall_span_m: 0.5, ..moving };
        let run = |cfg: ShieldConfig| {
            let mut f = SafetyFilter::new(cfg).unwrap();
            let wall = reading(None, Some(0.45), None);
            let mut late = 0;
            for k in 0..=15 {
                f.filter(&input(0.1 * k as f64, Pose2::new(0.05 * k as f64, 0.0, 0.0), &wall, &b), 0.0);
                late += usize::from(k >= 11 && f.last_was_override());
            }
            let none = reading(None, None, None);
            let r = f.filter(&input(1.6, Pose2::new(0.8, 0.0, 0.0), &none, &b), 0.5);
            (late, r)
        };
        let (late, r) = run(moving);
        assert!(late == 5 && r < 0.0, "growing wall: {late} late overrides, sent {r}");
        assert_eq!(run(walls), (0, 0.5));
        let rules_off = ShieldConfig {
            fixed_wall_span_m: 0.0,
            fixed_reobserve_s: 0.0,
            fixed_wall_extend_m: 0.0,
            ..walls
        };
        assert_eq!(run(rules_off), run(moving));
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
        s.filter.rate = 0.0;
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
    fn returns_expire_and_reset_forgets_them() {
        let b = Beam::default_three();
        let close = reading(None, Some(0.1), None);
        let none = reading(None, None, None);
        let memory = HitMemoryConfig { duration_s: 1.0, ..ShieldConfig::default().memory };
        let cfg = ShieldConfig { memory, ..Default::default() };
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
