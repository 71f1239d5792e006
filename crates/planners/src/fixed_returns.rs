//! Which remembered range returns are taken as fixed, for a filter that otherwise lets
//! every return move (the shield's `mover_speed_mps`).
//!
//! Letting every return move keeps the vehicle off a mover it saw a second ago, but a
//! wall's returns grow as well, and on the validation layouts the growth that helps most
//! among movers closes corridors and rooms (docs/planners.md, "Returns that may move").
//! Two things the beams show tell a fixed surface from a mover without any shape model:
//!
//! - **a straight run across the beam**: successive returns of one beam that stay within
//!   `tolerance_m` of the chord from the run's first return to its last, over at least
//!   `wall_span_m`, the chord at least 30 degrees off the beam. A side beam sweeping a wall
//!   draws one; a cylinder of up to 0.3 m radius curves away from a 0.5 m chord by 0.13 m,
//!   and a mover's returns move with it. A mover coming head-on draws a straight run too,
//!   but along the beam, which is why the angle counts.
//! - **a return seen again in place**: a return within `tolerance_m` of one at least
//!   `reobserve_s` older. Flying at a wall or a post head-on, the front beam returns the
//!   same point step after step; a mover at 0.1 m/s has moved 0.1 m in a second.
//!
//! A return is marked fixed once and stays so until the memory forgets it. A mover that
//! happens to draw a straight run (one flying alongside at the vehicle's speed) is taken
//! as fixed: the filter then treats it as it treats every return without growth.

use crate::hit_memory::HitPoint;
use std::collections::HashSet;
use trinav_core::{Beam, Vec2};

/// Successive returns of one beam farther apart than this (m) belong to different
/// surfaces: a run ends there.
const MAX_STEP_M: f64 = 0.3;

/// At most this many returns are kept per run: the straightness test looks back this far.
const MAX_RUN: usize = 32;

/// The rules' settings (see the module documentation); each 0 turns its rule off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedRules {
    /// Span of a straight run (m).
    pub wall_span_m: f64,
    /// Age difference of a return seen again in place (s).
    pub reobserve_s: f64,
    /// Distance from the chord, and between a return and its re-observation (m).
    pub tolerance_m: f64,
    /// Whether to record which returns are fixed ([`FixedReturns::is_fixed`]); without it
    /// only the walls being swept are tracked ([`FixedReturns::sweeping`]).
    pub mark: bool,
}

impl FixedRules {
    /// Whether any rule is on.
    pub fn any(&self) -> bool {
        self.wall_span_m > 0.0 || self.reobserve_s > 0.0
    }
}

/// The returns of one beam's current run: positions and times, oldest first, and whether
/// it has been long enough to be a wall's.
#[derive(Debug, Clone, Default)]
struct Run {
    points: Vec<(Vec2, f64)>,
    wall: bool,
}

/// Marks remembered returns as fixed; see the module documentation.
#[derive(Debug, Clone)]
pub struct FixedReturns {
    rules: FixedRules,
    runs: Vec<Run>,
    /// (time bits, beam) of every return marked fixed: a return is unique by both, as the
    /// memory holds at most one per beam and step.
    fixed: HashSet<(u64, usize)>,
}

impl FixedReturns {
    /// Nothing marked yet.
    pub fn new(rules: FixedRules) -> Self {
        Self { rules, runs: Vec::new(), fixed: HashSet::new() }
    }

    /// Forgets every run and mark.
    pub fn clear(&mut self) {
        self.runs.clear();
        self.fixed.clear();
    }

    /// Whether `h` has been marked fixed.
    pub fn is_fixed(&self, h: &HitPoint) -> bool {
        self.fixed.contains(&(h.t.to_bits(), h.beam))
    }

    /// The walls some beam is sweeping now: for each run taken as a wall's that a return of
    /// time `t` continued, its newest return and the unit direction it has been growing in
    /// (from its first return to its newest).
    pub fn sweeping(&self, t: f64) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        self.runs.iter().filter_map(move |run| {
            let (&(first, _), &(last, tl)) = (run.points.first()?, run.points.last()?);
            let d = last - first;
            let len = d.norm();
            (run.wall && tl == t && len > 0.0).then(|| (last, Vec2::new(d.x / len, d.y / len)))
        })
    }

    /// Takes in the returns of time `t` (the points of `memory` observed at `t`; `memory`
    /// is the whole memory after this step's update, oldest first) of `beams` on a vehicle
    /// at heading `yaw` (rad), with `dt` the control period (s), and forgets the marks of
    /// returns the memory no longer holds.
    pub fn observe(&mut self, t: f64, dt: f64, yaw: f64, beams: &[Beam], memory: &[HitPoint]) {
        if !self.rules.any() {
            return;
        }
        if self.rules.mark {
            let oldest = memory.first().map_or(t, |h| h.t);
            self.fixed.retain(|&(bits, _)| f64::from_bits(bits) >= oldest);
        }
        let tol2 = self.rules.tolerance_m * self.rules.tolerance_m;
        let new_from = memory.iter().rposition(|h| h.t < t).map_or(0, |i| i + 1);
        let (old, new) = memory.split_at(new_from);
        let n_beams = new.iter().map(|h| h.beam + 1).max().unwrap_or(0);
        if self.runs.len() < n_beams {
            self.runs.resize_with(n_beams, Run::default);
        }
        for (b, run) in self.runs.iter_mut().enumerate() {
            if !new.iter().any(|h| h.beam == b) {
                run.points.clear();
                run.wall = false;
            }
        }
        for h in new {
            if self.rules.mark && self.rules.reobserve_s > 0.0 {
                for q in old.iter().filter(|q| t - q.t >= self.rules.reobserve_s - 1e-9) {
                    if (q.p - h.p).norm2() <= tol2 {
                        self.fixed.insert((q.t.to_bits(), q.beam));
                        self.fixed.insert((h.t.to_bits(), h.beam));
                    }
                }
            }
            if self.rules.wall_span_m > 0.0 {
                let run = &mut self.runs[h.beam];
                extend_run(run, h.p, t, dt, self.rules.tolerance_m);
                let chord = h.p - run.points[0].0;
                let len = chord.norm();
                let along = Vec2::from_angle(yaw + beams.get(h.beam).map_or(0.0, |b| b.angle));
                // At least 30 degrees off the beam: |sin| of the angle between them >= 1/2.
                let across = len > 0.0 && chord.cross(along).abs() >= 0.5 * len;
                if len >= self.rules.wall_span_m && across {
                    run.wall = true;
                    if self.rules.mark {
                        for &(_, pt) in &run.points {
                            self.fixed.insert((pt.to_bits(), h.beam));
                        }
                    }
                }
            }
        }
    }
}

/// Appends the return `p` of time `t` to `run` if it continues it: the previous return was
/// one period earlier, no farther than [`MAX_STEP_M`], and every return of the run stays
/// within `tol` of the chord from the run's first return to `p`. Otherwise the run starts
/// again, from the previous return if that one is near enough, else from `p`.
fn extend_run(run: &mut Run, p: Vec2, t: f64, dt: f64, tol: f64) {
    let continues =
        run.points.last().is_some_and(|&(q, tq)| (t - tq) <= 1.5 * dt && (p - q).norm() <= MAX_STEP_M);
    if !continues {
        run.points.clear();
        run.points.push((p, t));
        run.wall = false;
        return;
    }
    let straight = {
        let a = run.points[0].0;
        let chord = p - a;
        let len = chord.norm();
        len <= 1e-12 || run.points.iter().all(|&(q, _)| (q - a).cross(chord).abs() / len <= tol)
    };
    if !straight {
        let last = *run.points.last().expect("a continued run has a return");
        run.points.clear();
        run.points.push(last);
        run.wall = false;
    }
    run.points.push((p, t));
    if run.points.len() > MAX_RUN {
        run.points.remove(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RULES: FixedRules =
        FixedRules { wall_span_m: 0.5, reobserve_s: 0.5, tolerance_m: 0.06, mark: true };

    /// Feeds one return per step of the left beam (`path[k]` at time 0.1 k, the vehicle
    /// heading along +x, so the beam looks along +y) into a memory that keeps everything,
    /// and returns which of them end up fixed.
    fn feed(rules: FixedRules, path: &[Vec2]) -> Vec<bool> {
        let beams = Beam::default_three();
        let mut memory: Vec<HitPoint> = Vec::new();
        let mut f = FixedReturns::new(rules);
        for (k, &p) in path.iter().enumerate() {
            let t = 0.1 * k as f64;
            memory.push(HitPoint { p, t, beam: 1 });
            f.observe(t, 0.1, 0.0, &beams, &memory);
        }
        memory.iter().map(|h| f.is_fixed(h)).collect()
    }

    #[test]
    fn a_wall_swept_by_a_side_beam_is_fixed_once_the_run_is_long_enough() {
        // Returns 0.05 m apart along a straight wall, with up to +-0.025 m of range noise.
        let noise = [0.025, -0.015, 0.0, 0.018, -0.025, 0.01, -0.005, 0.02, -0.01, 0.0, 0.025, -0.02];
        let path: Vec<Vec2> = (0..12).map(|k| Vec2::new(0.05 * k as f64, 0.5 + noise[k])).collect();
        let fixed = feed(RULES, &path);
        // The chord from the first return reaches 0.5 m at the eleventh.
        assert!(fixed.iter().all(|&f| f), "{fixed:?}");
        let short = feed(RULES, &path[..10]);
        assert!(short.iter().all(|&f| !f), "a 0.45 m run was taken as a wall: {short:?}");
        let off = feed(FixedRules { wall_span_m: 0.0, ..RULES }, &path);
        assert!(off.iter().all(|&f| !f));
    }

    #[test]
    fn a_wall_being_swept_points_the_way_it_goes_on_until_the_beam_leaves_it() {
        let beams = Beam::default_three();
        let mut memory: Vec<HitPoint> = Vec::new();
        let mut f = FixedReturns::new(RULES);
        for k in 0..12 {
            let t = 0.1 * k as f64;
            memory.push(HitPoint { p: Vec2::new(0.05 * k as f64, 0.5), t, beam: 1 });
            f.observe(t, 0.1, 0.0, &beams, &memory);
            let sweeping: Vec<(Vec2, Vec2)> = f.sweeping(t).collect();
            if k < 10 {
                assert!(sweeping.is_empty(), "step {k}: a 0.{k}5 m run is not a wall yet");
            } else {
                assert_eq!(sweeping.len(), 1);
                let (last, dir) = sweeping[0];
                assert!(
                    (last.x - 0.05 * k as f64).abs() < 1e-12
                        && (dir.x - 1.0).abs() < 1e-12
                        && dir.y.abs() < 1e-12
                );
            }
        }
        // The beam loses the wall (its end): nothing is swept any more.
        f.observe(1.2, 0.1, 0.0, &beams, &memory);
        assert_eq!(f.sweeping(1.2).count(), 0);
    }

    #[test]
    fn a_mover_coming_along_the_beam_is_not_a_wall() {
        // 0.6 m of straight returns, but along the left beam (+y): a mover closing in.
        let path: Vec<Vec2> = (0..13).map(|k| Vec2::new(0.0, 1.2 - 0.05 * k as f64)).collect();
        assert!(feed(FixedRules { reobserve_s: 0.0, ..RULES }, &path).iter().all(|&f| !f));
    }

    #[test]
    fn a_post_swept_by_a_side_beam_is_not_a_wall() {
        // A side beam passing a 0.3 m cylinder 0.2 m off its axis: the returns follow the
        // near arc, which leaves every chord longer than a few centimetres.
        let (c, r) = (Vec2::new(0.3, 0.5), 0.3);
        let path: Vec<Vec2> = (0..12)
            .map(|k| {
                let x = 0.05 * k as f64;
                let dx: f64 = x - c.x;
                Vec2::new(x, c.y - (r * r - dx * dx).max(0.0).sqrt())
            })
            .collect();
        assert!(feed(FixedRules { reobserve_s: 0.0, ..RULES }, &path).iter().all(|&f| !f));
    }

    #[test]
    fn a_point_seen_again_in_place_is_fixed_and_a_mover_is_not() {
        // Head-on at a wall: the same point every step. A mover at 0.15 m/s along the beam.
        let still: Vec<Vec2> = (0..8).map(|_| Vec2::new(1.0, 0.0)).collect();
        let fixed = feed(FixedRules { wall_span_m: 0.0, ..RULES }, &still);
        // The sixth return (t = 0.5) is the first 0.5 s after another.
        assert_eq!(fixed, [true, true, true, false, false, true, true, true]);
        let mover: Vec<Vec2> = (0..12).map(|k| Vec2::new(1.0 - 0.015 * k as f64, 0.0)).collect();
        assert!(feed(FixedRules { wall_span_m: 0.0, ..RULES }, &mover).iter().all(|&f| !f));
        let mover: Vec<Vec2> = (0..12).map(|k| Vec2::new(0.015 * k as f64, 0.3)).collect();
        assert!(feed(RULES, &mover).iter().all(|&f| !f));
    }

    #[test]
    fn marks_go_with_the_returns_the_memory_forgets() {
        let beams = Beam::default_three();
        let mut f = FixedReturns::new(RULES);
        let a = HitPoint { p: Vec2::new(1.0, 0.0), t: 0.0, beam: 0 };
        let b = HitPoint { t: 0.5, ..a };
        f.observe(0.0, 0.1, 0.0, &beams, &[a]);
        f.observe(0.5, 0.1, 0.0, &beams, &[a, b]);
        assert!(f.is_fixed(&a) && f.is_fixed(&b));
        f.observe(0.6, 0.1, 0.0, &beams, &[b]);
        assert!(!f.is_fixed(&a) && f.is_fixed(&b));
        f.clear();
        assert!(!f.is_fixed(&b));
    }
}
