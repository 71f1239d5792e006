//! The paper's scenario suite (SPEC section 6) and training world, generated as
//! [`Scenario`]s deterministically from (suite, size, level, layout seed).
//!
//! Layout rules ([`SuiteRules`]): start (0, 0) at the workspace centre with yaw 0;
//! targets evenly spaced (with a seeded offset) along an arc of the square ring that
//! encloses the obstacle field; cylinders of radius 0.2 m inside a square field. Every
//! obstacle's whole movement range keeps [`SuiteRules::start_clearance_m`] from the start
//! and [`SuiteRules::target_clearance_m`] from every target; static cylinders keep a
//! passable gap from each other; a moving cylinder's range never touches a static one;
//! moving cylinders do not overlap each other at t = 0 (they may pass through each other
//! later: they are not solid to each other) and, where the rules say so, cross the routes
//! to the targets rather than run along them. Two rule sets exist ([`Suite`]): `paper`,
//! fitted to the paper's published path lengths and clearances, and `dense`.

use crate::{
    family::{
        cell_rng, ArenaRules, FamilyRules, ForestRules, MixedRules, TrafficRules, WallsRules,
        GENERATOR_REVISION,
    },
    obstacle::ObstacleSpec,
    scenario::{Scenario, StartPose, Target, DEFAULT_CAPTURE_RADIUS},
    workspace::Workspace,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use trinav_core::geometry::point_segment_distance;
use trinav_core::{Segment, Shape, Vec2};

pub use crate::suite_cell::{Level, SuiteSize};

/// Which generator a suite cell comes from.
///
/// `paper` is fitted to the paper's published path lengths and clearances by
/// `trinav calibrate` (docs/evaluation.md, "The calibrated paper suite"), with a field
/// extent per congestion level; `paper-v1` is its first fit, one rule set per size (the
/// family presets train and were chosen on it, so their weights stay reproducible); `dense` spreads
/// the obstacles over the whole target ring (the paper presets train on it, and its
/// numbers stay reproducible). Both
/// place cylinders under [`SuiteRules`]. The others are the world families of
/// [`crate::family`] (docs/families.md), a generalisation benchmark over the same cell keys
/// and layout seeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Suite {
    /// Rules fitted to the paper's tables (the default).
    #[default]
    Paper,
    /// The first fit: one rule set per size.
    #[serde(rename = "paper-v1")]
    #[cfg_attr(feature = "clap", value(name = "paper-v1"))]
    PaperV1,
    /// Obstacles spread over the whole ring, targets all around it.
    Dense,
    /// Many static cylinders of radius 0.05-0.3 m, and movers.
    Forest,
    /// Walls with doors, L-shapes and corridors inside a walled perimeter.
    Walls,
    /// A walled room of 1.5-4 m with 5 cm posts.
    Arena,
    /// Movers and pendulums crossing the routes at 0.1-0.5 m/s.
    Traffic,
    /// One of forest, walls, arena and traffic per layout.
    Mixed,
}

/// What generates a suite's cells of one size, as recorded in evaluation manifests: the
/// placement rules of `paper` / `dense` (serialised exactly as before the families
/// existed, so older manifests still match), or a family's parameters and the generator
/// revision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SuiteDescription {
    /// `paper`, `paper-v1` or `dense`.
    Rules(SuiteRules),
    /// A world family.
    Family {
        /// [`crate::family::GENERATOR_REVISION`].
        revision: u32,
        /// The family's parameters.
        rules: FamilyRules,
    },
}

impl Suite {
    /// Every suite, the default first.
    pub const ALL: [Suite; 8] = [
        Suite::Paper,
        Suite::PaperV1,
        Suite::Dense,
        Suite::Forest,
        Suite::Walls,
        Suite::Arena,
        Suite::Traffic,
        Suite::Mixed,
    ];

    /// The suite's name as written on the command line and in files.
    pub fn as_str(&self) -> &'static str {
        match self {
            Suite::Paper => "paper",
            Suite::PaperV1 => "paper-v1",
            Suite::Dense => "dense",
            Suite::Forest => "forest",
            Suite::Walls => "walls",
            Suite::Arena => "arena",
            Suite::Traffic => "traffic",
            Suite::Mixed => "mixed",
        }
    }

    /// Every suite's name, comma-separated, for error messages and help.
    pub fn names() -> String {
        Suite::ALL.map(|s| s.as_str()).join(", ")
    }

    /// The cylinder placement rules of one size (`paper`, `paper-v1`, `dense`); `None` for
    /// a family.
    pub fn rules(&self, size: SuiteSize) -> Option<SuiteRules> {
        match self {
            Suite::Paper => Some(SuiteRules::paper(size)),
            Suite::PaperV1 => Some(SuiteRules::paper_v1(size)),
            Suite::Dense => Some(SuiteRules::dense(size)),
            _ => None,
        }
    }

    /// A family's parameters of one size; `None` for `paper` and `dense`.
    pub fn family_rules(&self, size: SuiteSize) -> Option<FamilyRules> {
        Some(match self {
            Suite::Paper | Suite::PaperV1 | Suite::Dense => return None,
            Suite::Forest => FamilyRules::Forest(ForestRules::for_size(size)),
            Suite::Walls => FamilyRules::Walls(WallsRules::for_size(size)),
            Suite::Arena => FamilyRules::Arena(ArenaRules::for_size(size)),
            Suite::Traffic => FamilyRules::Traffic(TrafficRules::for_size(size)),
            Suite::Mixed => FamilyRules::Mixed(Box::new(MixedRules::for_size(size))),
        })
    }

    /// What generates this suite's cells of one size (recorded in manifests).
    pub fn description(&self, size: SuiteSize) -> SuiteDescription {
        match (self.rules(size), self.family_rules(size)) {
            (Some(r), _) => SuiteDescription::Rules(r),
            (None, Some(rules)) => SuiteDescription::Family { revision: GENERATOR_REVISION, rules },
            (None, None) => unreachable!("every suite has rules or family rules"),
        }
    }

    /// The random stream's family code (the high half of the stream number); `dense` and
    /// `paper` keep the codes they always had, and `paper-v1` shares `paper`'s, so its
    /// cells are the ones `paper` generated before the per-level fit.
    fn stream_code(&self) -> u64 {
        match self {
            Suite::Dense => 0x5,
            Suite::Paper | Suite::PaperV1 => 0x6,
            Suite::Forest => 0x10,
            Suite::Walls => 0x11,
            Suite::Arena => 0x12,
            Suite::Traffic => 0x13,
            Suite::Mixed => 0x14,
        }
    }

    /// One cell of the suite: `size`, congestion `level`, layout `layout_seed`.
    pub fn cell(&self, size: SuiteSize, level: Level, layout_seed: u64) -> Scenario {
        match (self.rules(size), self.family_rules(size)) {
            (Some(rules), _) => cell_with_rules(*self, &rules, size, level, layout_seed),
            (None, Some(family)) => {
                let mut rng = cell_rng(self.stream_code(), size, level, layout_seed);
                family.generate(&format!("{self}-{size}-{level}-{layout_seed}"), level, &mut rng)
            }
            (None, None) => unreachable!("every suite has rules or family rules"),
        }
    }
}

impl std::fmt::Display for Suite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Suite {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Suite::ALL
            .into_iter()
            .find(|x| x.as_str() == s)
            .ok_or_else(|| format!("unknown suite `{s}`; expected one of {}", Suite::names()))
    }
}

pub use crate::suite_rules::{SuiteRules, MIN_POINT_CLEARANCE_M};

/// One cell of `suite`, generated under `rules` (the suite's own, or a calibration
/// candidate's). The random stream depends on the suite, size, level and seed only. Meant
/// for `paper` and `dense`; a family's cells come from [`Suite::cell`].
pub fn cell_with_rules(
    suite: Suite,
    rules: &SuiteRules,
    size: SuiteSize,
    level: Level,
    layout_seed: u64,
) -> Scenario {
    let (ns, nd) = level.counts(size);
    let mut rng = ChaCha8Rng::seed_from_u64(layout_seed);
    // The dense suite keeps the stream it always had, so its layouts are unchanged.
    rng.set_stream(suite.stream_code() << 32 | (size.side_m() as u64) << 8 | level.code());
    generate(&format!("{suite}-{size}-{level}-{layout_seed}"), &rules.at_level(level), ns, nd, &mut rng)
}

/// The paper's training world: 20 x 20 m, 16 static cylinders of radius 0.2 m, start at
/// the centre, eight targets on the perimeter ring (the `dense` suite's rules).
pub fn training_world(seed: u64) -> Scenario {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(0x7u64 << 32);
    generate(&format!("training-{seed}"), &SuiteRules::dense(SuiteSize::S20), 16, 0, &mut rng)
}

/// Generates a layout with `n_static` static and `n_dynamic` moving cylinders under `rules`.
/// Deterministic in `rng`. If the rules are too tight for the counts it restarts with
/// fresh draws (at most 100 times), then keeps the attempt that placed the most obstacles.
pub fn generate(
    name: &str,
    rules: &SuiteRules,
    n_static: usize,
    n_dynamic: usize,
    rng: &mut ChaCha8Rng,
) -> Scenario {
    let targets = place_targets(rules, rng);
    let start = Vec2::new(0.0, 0.0);
    let mut best: Vec<ObstacleSpec> = Vec::new();
    for _attempt in 0..100 {
        let mut obs: Vec<ObstacleSpec> = Vec::with_capacity(n_static + n_dynamic);
        let ok = place(rules, n_static, n_dynamic, start, &targets, rng, &mut obs);
        if ok {
            best = obs;
            break;
        }
        if obs.len() > best.len() {
            best = obs;
        }
    }
    let mut sc = Scenario::empty(
        name,
        Workspace::centred_square(rules.side_m),
        StartPose { x: 0.0, y: 0.0, yaw: 0.0 },
        targets[0],
    );
    sc.targets = targets;
    sc.obstacles = best;
    sc
}

/// Targets evenly spaced along the arc, with a seeded offset of up to one spacing.
fn place_targets(rules: &SuiteRules, rng: &mut ChaCha8Rng) -> Vec<Target> {
    let a = rules.ring_half_m();
    let perim = 8.0 * a;
    let n = rules.targets;
    let arc = rules.target_arc * perim;
    // A whole ring has no middle: it starts at (a, 0). An arc is centred on +x, ahead.
    let first = if rules.target_arc < 1.0 { -0.5 * arc } else { 0.0 };
    let offset = rng.random::<f64>() * arc / n as f64;
    let at = |k: usize| {
        let p = ring_point(a, first + offset + k as f64 * arc / n as f64);
        Target { x: p.x, y: p.y, radius: DEFAULT_CAPTURE_RADIUS }
    };
    if rules.interleave_targets {
        bit_reversed_order(n).into_iter().map(at).collect()
    } else {
        (0..n).map(at).collect()
    }
}

/// 0..n in bit-reversed order of their ceil(log2 n)-bit indices (0, 4, 2, 6, 1, 5, 3, 7
/// for n = 8), skipping indices >= n: every prefix is spread over the whole range.
pub(crate) fn bit_reversed_order(n: usize) -> Vec<usize> {
    let bits = usize::BITS - (n.max(2) - 1).leading_zeros();
    (0..1usize << bits).map(|i| i.reverse_bits() >> (usize::BITS - bits)).filter(|&i| i < n).collect()
}

/// Point at arc length `s` along the square of half-side `a`, starting at (a, 0), CCW.
pub(crate) fn ring_point(a: f64, s: f64) -> Vec2 {
    let s = s.rem_euclid(8.0 * a);
    // Corners: (a, a) at a, (-a, a) at 3a, (-a, -a) at 5a, (a, -a) at 7a.
    if s < a {
        Vec2::new(a, s)
    } else if s < 3.0 * a {
        Vec2::new(a - (s - a), a)
    } else if s < 5.0 * a {
        Vec2::new(-a, a - (s - 3.0 * a))
    } else if s < 7.0 * a {
        Vec2::new(-a + (s - 5.0 * a), -a)
    } else {
        Vec2::new(a, -a + (s - 7.0 * a))
    }
}

/// Shortest distance between two segments (zero where they cross).
pub(crate) fn segment_distance(p: (Vec2, Vec2), q: (Vec2, Vec2)) -> f64 {
    let side = |a: Vec2, b: Vec2, c: Vec2| (b - a).cross(c - a);
    let crosses =
        side(p.0, p.1, q.0) * side(p.0, p.1, q.1) < 0.0 && side(q.0, q.1, p.0) * side(q.0, q.1, p.1) < 0.0;
    if crosses {
        return 0.0;
    }
    point_segment_distance(p.0, q.0, q.1)
        .min(point_segment_distance(p.1, q.0, q.1))
        .min(point_segment_distance(q.0, p.0, p.1))
        .min(point_segment_distance(q.1, p.0, p.1))
}

/// Whether a moving cylinder from `from` to `to` crosses every start-target route it
/// comes near steeply enough (the "not from behind" rule).
fn crosses_routes(rules: &SuiteRules, from: Vec2, to: Vec2, start: Vec2, targets: &[Target]) -> bool {
    if rules.route_alignment_max >= 1.0 {
        return true;
    }
    let motion = to - from;
    let len = motion.norm();
    targets.iter().all(|t| {
        let route = t.position() - start;
        let near = segment_distance((from, to), (start, t.position())) - rules.radius <= rules.route_margin_m;
        !near || motion.dot(route).abs() <= rules.route_alignment_max * len * route.norm()
    })
}

fn place(
    rules: &SuiteRules,
    n_static: usize,
    n_dynamic: usize,
    start: Vec2,
    targets: &[Target],
    rng: &mut ChaCha8Rng,
    obs: &mut Vec<ObstacleSpec>,
) -> bool {
    let r = rules.radius;
    let field = rules.field_half_m();
    let clear_of_points = |sw: &Segment| {
        let s = Shape::Segment(*sw);
        s.surface_distance(start) >= rules.start_clearance_m
            && targets.iter().all(|t| s.surface_distance(t.position()) >= rules.target_clearance_m)
    };
    let u = |rng: &mut ChaCha8Rng| (rng.random::<f64>() * 2.0 - 1.0) * field;
    for _ in 0..n_static {
        let mut placed = false;
        for _ in 0..1000 {
            let c = Vec2::new(u(rng), u(rng));
            let o = ObstacleSpec::cylinder(c.x, c.y, r);
            if !clear_of_points(&o.swept()) {
                continue;
            }
            if obs.iter().all(|q| (q.position_at(0.0) - c).norm() >= 2.0 * r + rules.static_gap_m) {
                obs.push(o);
                placed = true;
                break;
            }
        }
        if !placed {
            return false;
        }
    }
    let n_st = obs.len();
    let (v_lo, v_hi) = rules.speed_mps;
    for _ in 0..n_dynamic {
        let mut placed = false;
        for _ in 0..1000 {
            let c = Vec2::new(u(rng), u(rng));
            let len = rules.range_len_m.0 + rng.random::<f64>() * (rules.range_len_m.1 - rules.range_len_m.0);
            let ang = rng.random::<f64>() * 2.0 * PI;
            let phase = rng.random::<f64>();
            // A fixed speed draws nothing, which keeps the dense suite's stream as it was.
            let speed = if v_hi > v_lo { v_lo + rng.random::<f64>() * (v_hi - v_lo) } else { v_lo };
            let to = c + Vec2::from_angle(ang) * len;
            if to.x.abs() > field || to.y.abs() > field {
                continue;
            }
            if !crosses_routes(rules, c, to, start, targets) {
                continue;
            }
            let o = ObstacleSpec::linear(c.x, c.y, r, to, speed, phase);
            let sw = o.swept();
            if !clear_of_points(&sw) {
                continue;
            }
            let sws = Shape::Segment(sw);
            let clear_static = obs[..n_st]
                .iter()
                .all(|q| sws.surface_distance(q.position_at(0.0)) >= r + rules.dynamic_static_gap_m);
            let p0 = o.position_at(0.0);
            let clear_dyn = obs[n_st..].iter().all(|q| (q.position_at(0.0) - p0).norm() >= 2.0 * r);
            if clear_static && clear_dyn {
                obs.push(o);
                placed = true;
                break;
            }
        }
        if !placed {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::Motion;

    #[test]
    fn counts_and_determinism() {
        for suite in [Suite::Paper, Suite::PaperV1, Suite::Dense] {
            for size in SuiteSize::ALL {
                for level in Level::ALL {
                    let a = suite.cell(size, level, 7);
                    let b = suite.cell(size, level, 7);
                    assert_eq!(a, b);
                    let (ns, nd) = level.counts(size);
                    assert_eq!(
                        a.obstacles.iter().filter(|o| !o.is_dynamic()).count(),
                        ns,
                        "{suite} {size} {level}"
                    );
                    assert_eq!(
                        a.obstacles.iter().filter(|o| o.is_dynamic()).count(),
                        nd,
                        "{suite} {size} {level}"
                    );
                    assert_eq!(a.targets.len(), 8);
                    a.validate().unwrap();
                }
            }
            assert_ne!(
                suite.cell(SuiteSize::S20, Level::High, 1),
                suite.cell(SuiteSize::S20, Level::High, 2)
            );
        }
        assert_ne!(
            Suite::Paper.cell(SuiteSize::S5, Level::High, 1),
            Suite::Dense.cell(SuiteSize::S5, Level::High, 1)
        );
        let tw = training_world(3);
        assert_eq!(tw.obstacles.len(), 16);
        assert!(tw.obstacles.iter().all(|o| !o.is_dynamic() && o.radius() == 0.2));
    }

    #[test]
    fn each_level_of_paper_places_its_obstacles_in_its_own_field_and_paper_v1_is_the_first_fit() {
        for size in SuiteSize::ALL {
            let (paper, v1) = (SuiteRules::paper(size), SuiteRules::paper_v1(size));
            let by_level = paper.field_frac_by_level.expect("paper has a field per level");
            // Everything else is paper-v1's, and an empty cell is the same world in both.
            assert_eq!(SuiteRules { field_frac_by_level: None, ..paper }, v1);
            let empty = |s: Suite| s.cell(size, Level::None, 3);
            assert_eq!(empty(Suite::Paper).targets, empty(Suite::PaperV1).targets);
            assert!(empty(Suite::Paper).obstacles.is_empty());
            for (level, frac) in by_level.levels() {
                let r = paper.at_level(level);
                assert_eq!(r.field_frac, frac);
                assert_eq!(r.field_frac_by_level, None);
                let half = r.field_half_m();
                let mut reach = 0.0f64;
                for seed in 0..16 {
                    let sc = Suite::Paper.cell(size, level, seed);
                    for o in &sc.obstacles {
                        let (a, b) = o.movement_range();
                        for p in [a, b] {
                            assert!(
                                p.x.abs() <= half + 1e-9 && p.y.abs() <= half + 1e-9,
                                "{size} {level} {p:?}"
                            );
                            reach = reach.max(p.x.abs().max(p.y.abs()));
                        }
                    }
                }
                // The field is used: its outer tenth holds some obstacle over 16 layouts.
                assert!(reach > 0.9 * half, "{size} {level}: reach {reach} of {half}");
                // paper-v1 ignores the level: one field for all.
                assert_eq!(v1.at_level(level), v1);
            }
        }
    }

    #[test]
    fn targets_on_ring() {
        for suite in [Suite::Paper, Suite::Dense] {
            let sc = suite.cell(SuiteSize::S20, Level::Low, 1);
            let a = suite.rules(SuiteSize::S20).unwrap().ring_half_m();
            for t in &sc.targets {
                let on = ((t.x.abs() - a).abs() < 1e-9 && t.y.abs() <= a + 1e-9)
                    || ((t.y.abs() - a).abs() < 1e-9 && t.x.abs() <= a + 1e-9);
                assert!(on, "{suite} {t:?}");
            }
        }
    }

    #[test]
    fn an_arc_of_targets_lies_ahead_and_its_prefixes_spread_over_it() {
        let rules =
            SuiteRules { target_arc: 0.25, interleave_targets: true, ..SuiteRules::dense(SuiteSize::S5) };
        let a = rules.ring_half_m();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let t = place_targets(&rules, &mut rng);
        // A quarter of the ring centred on +x is its right-hand side: x = a, |y| <= a.
        assert!(t.iter().all(|t| (t.x - a).abs() < 1e-9 && t.y.abs() <= a + 1e-9), "{t:?}");
        // The first two are half the arc apart; without interleaving they are neighbours.
        assert!((t[0].y - t[1].y).abs() > 0.9 * a, "{t:?}");
        assert_eq!(bit_reversed_order(8), vec![0, 4, 2, 6, 1, 5, 3, 7]);
        assert_eq!(bit_reversed_order(5), vec![0, 4, 2, 1, 3]);
        assert_eq!(bit_reversed_order(1), vec![0]);
    }

    #[test]
    fn movers_near_a_route_cross_it() {
        let rules = SuiteRules::paper(SuiteSize::S20);
        for seed in 0..20 {
            let sc = Suite::Paper.cell(SuiteSize::S20, Level::High, seed);
            for o in sc.obstacles.iter().filter(|o| o.is_dynamic()) {
                let (from, to) = o.movement_range();
                assert!(
                    crosses_routes(&rules, from, to, Vec2::new(0.0, 0.0), &sc.targets),
                    "seed {seed}: {o:?}"
                );
                let ObstacleSpec::Cylinder { motion: Some(Motion::Linear { speed, .. }), .. } = o else {
                    panic!("{o:?}")
                };
                assert!((rules.speed_mps.0..=rules.speed_mps.1).contains(speed), "{speed}");
            }
        }
        // A mover along the +x route is refused, one across it is kept.
        let t = [Target { x: 5.0, y: 0.0, radius: 0.1 }];
        let o = Vec2::new(0.0, 0.0);
        assert!(!crosses_routes(&rules, Vec2::new(2.0, 0.1), Vec2::new(3.0, 0.1), o, &t));
        assert!(crosses_routes(&rules, Vec2::new(2.5, -0.5), Vec2::new(2.5, 0.5), o, &t));
        assert!(
            segment_distance(
                (Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0)),
                (Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0))
            ) == 0.0
        );
    }

    #[test]
    fn suite_names_parse_and_a_bad_one_lists_them() {
        assert_eq!("dense".parse::<Suite>(), Ok(Suite::Dense));
        assert_eq!(
            "papr".parse::<Suite>().unwrap_err(),
            "unknown suite `papr`; expected one of paper, paper-v1, dense, forest, walls, arena, traffic, mixed"
        );
        assert_eq!("walls".parse::<Suite>(), Ok(Suite::Walls));
    }
}
