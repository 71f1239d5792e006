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
    obstacle::{ObstacleSpec, DEFAULT_CYLINDER_RADIUS, DEFAULT_OBSTACLE_SPEED},
    scenario::{Scenario, StartPose, Target, DEFAULT_CAPTURE_RADIUS},
    workspace::Workspace,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use trinav_core::error::{check_positive, check_positive_at_most, check_range, ConfigError};
use trinav_core::geometry::point_segment_distance;
use trinav_core::{Segment, Shape, Vec2};

/// Workspace size of a suite cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SuiteSize {
    /// 5 x 5 m.
    #[serde(rename = "5")]
    #[cfg_attr(feature = "clap", value(name = "5", alias = "5x5"))]
    S5,
    /// 20 x 20 m.
    #[serde(rename = "20")]
    #[cfg_attr(feature = "clap", value(name = "20", alias = "20x20"))]
    S20,
}

impl SuiteSize {
    /// Both sizes.
    pub const ALL: [SuiteSize; 2] = [SuiteSize::S5, SuiteSize::S20];

    /// Side length (m).
    pub fn side_m(&self) -> f64 {
        f64::from(self.metres())
    }

    /// Side length in whole metres (5 or 20), as CSVs and tables print it.
    pub fn metres(&self) -> u32 {
        match self {
            SuiteSize::S5 => 5,
            SuiteSize::S20 => 20,
        }
    }
}

impl std::fmt::Display for SuiteSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.metres())
    }
}

impl TryFrom<u32> for SuiteSize {
    type Error = String;
    /// A side in whole metres: 5 or 20.
    fn try_from(m: u32) -> Result<Self, String> {
        SuiteSize::ALL
            .into_iter()
            .find(|s| s.metres() == m)
            .ok_or_else(|| format!("{m} is not a suite size (allowed: 5, 20)"))
    }
}

impl std::str::FromStr for SuiteSize {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "5" | "5x5" => Ok(SuiteSize::S5),
            "20" | "20x20" => Ok(SuiteSize::S20),
            _ => Err(format!("unknown suite size `{s}`; expected 5 or 20")),
        }
    }
}

/// Congestion level of a suite cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// No obstacles.
    None,
    /// Low congestion.
    Low,
    /// Moderate congestion.
    Moderate,
    /// High congestion.
    High,
}

impl Level {
    /// Every level, in increasing congestion.
    pub const ALL: [Level; 4] = [Level::None, Level::Low, Level::Moderate, Level::High];

    /// (static, dynamic) obstacle counts for a size (SPEC section 6 table).
    pub fn counts(&self, size: SuiteSize) -> (usize, usize) {
        let k = match self {
            Level::None => 0,
            Level::Low => 1,
            Level::Moderate => 2,
            Level::High => 4,
        };
        let n = match size {
            SuiteSize::S5 => k,
            SuiteSize::S20 => 4 * k,
        };
        (n, n)
    }

    fn code(&self) -> u64 {
        *self as u64
    }

    /// Position in [`Level::ALL`] (0 for none to 3 for high): the index of per-level counts.
    pub fn index(&self) -> usize {
        *self as usize
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Level::None => "none",
            Level::Low => "low",
            Level::Moderate => "moderate",
            Level::High => "high",
        })
    }
}

impl std::str::FromStr for Level {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Level::None),
            "low" => Ok(Level::Low),
            "moderate" => Ok(Level::Moderate),
            "high" => Ok(Level::High),
            _ => Err(format!("unknown level `{s}`; expected none, low, moderate or high")),
        }
    }
}

/// Which generator a suite cell comes from.
///
/// `paper` is fitted to the paper's published path lengths and clearances by
/// `trinav calibrate` (docs/evaluation.md, "The calibrated paper suite"); `dense` is the
/// generator used before that fit, kept so every earlier number stays reproducible. Both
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
    /// `paper` or `dense`.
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
    pub const ALL: [Suite; 7] =
        [Suite::Paper, Suite::Dense, Suite::Forest, Suite::Walls, Suite::Arena, Suite::Traffic, Suite::Mixed];

    /// The suite's name as written on the command line and in files.
    pub fn as_str(&self) -> &'static str {
        match self {
            Suite::Paper => "paper",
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

    /// The cylinder placement rules of one size (`paper`, `dense`); `None` for a family.
    pub fn rules(&self, size: SuiteSize) -> Option<SuiteRules> {
        match self {
            Suite::Paper => Some(SuiteRules::paper(size)),
            Suite::Dense => Some(SuiteRules::dense(size)),
            _ => None,
        }
    }

    /// A family's parameters of one size; `None` for `paper` and `dense`.
    pub fn family_rules(&self, size: SuiteSize) -> Option<FamilyRules> {
        Some(match self {
            Suite::Paper | Suite::Dense => return None,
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
    /// `paper` keep the codes they always had.
    fn stream_code(&self) -> u64 {
        match self {
            Suite::Dense => 0x5,
            Suite::Paper => 0x6,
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

/// Placement rules of the generator (all distances are surface distances, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteRules {
    /// Side of the square workspace centred at the origin (m).
    pub side_m: f64,
    /// Targets' square half-side as a fraction of the workspace half-side.
    pub target_ring: f64,
    /// Share of the targets' square perimeter the targets are spread over, in (0, 1]:
    /// 1 is the whole ring (starting at (a, 0), counter-clockwise); below 1 an arc centred
    /// on the start heading (+x).
    pub target_arc: f64,
    /// Order the targets so that any first N of them are spread over the arc (bit-reversed
    /// index order) rather than adjacent; `eval --targets N` flies the first N.
    pub interleave_targets: bool,
    /// Targets per layout.
    pub targets: usize,
    /// Obstacle radius (m).
    pub radius: f64,
    /// Half-side of the square obstacle field as a fraction of the largest one that keeps
    /// `target_clearance_m` from the ring, in (0, 1].
    pub field_frac: f64,
    /// Minimum distance from the start point to any obstacle's swept range (m).
    pub start_clearance_m: f64,
    /// Minimum distance from every target to any obstacle's swept range (m).
    pub target_clearance_m: f64,
    /// Minimum gap between static cylinders (m).
    pub static_gap_m: f64,
    /// Minimum gap between a moving cylinder's range and a static cylinder (m).
    pub dynamic_static_gap_m: f64,
    /// Movement range length (m): uniform in [min, max].
    pub range_len_m: (f64, f64),
    /// Moving obstacles' speed (m/s): uniform in [min, max] per obstacle.
    pub speed_mps: (f64, f64),
    /// "No dynamic obstacle approaches from behind": a moving cylinder whose range comes
    /// within `route_margin_m` of the straight route from the start to a target must
    /// cross that route, |cos(angle between its motion and the route)| <= this value, in
    /// [0, 1]; 1 disables the rule.
    pub route_alignment_max: f64,
    /// Distance from a route within which the alignment rule applies (m).
    pub route_margin_m: f64,
}

impl SuiteRules {
    /// The `dense` suite's rules of a size.
    pub fn dense(size: SuiteSize) -> Self {
        let common = Self {
            side_m: size.side_m(),
            target_ring: 0.85,
            target_arc: 1.0,
            interleave_targets: false,
            targets: 8,
            radius: DEFAULT_CYLINDER_RADIUS,
            field_frac: 1.0,
            start_clearance_m: 0.4,
            target_clearance_m: 0.3,
            static_gap_m: 0.3,
            dynamic_static_gap_m: 0.1,
            range_len_m: (0.5, 1.2),
            speed_mps: (DEFAULT_OBSTACLE_SPEED, DEFAULT_OBSTACLE_SPEED),
            route_alignment_max: 1.0,
            route_margin_m: 0.0,
        };
        match size {
            SuiteSize::S5 => common,
            SuiteSize::S20 => {
                Self { start_clearance_m: 0.6, target_clearance_m: 0.4, range_len_m: (1.0, 3.0), ..common }
            }
        }
    }

    /// The `paper` suite's rules of a size: the `dense` generator's rules with the values
    /// `trinav calibrate` fitted (configs/calibrate/*.toml, docs/evaluation.md). The
    /// moving obstacles' mean speed is half the UAV's (the paper's statement) and they
    /// cross the routes instead of following them (its "not from behind").
    pub fn paper(size: SuiteSize) -> Self {
        let dense = Self::dense(size);
        let common =
            Self { interleave_targets: true, speed_mps: (0.15, 0.35), route_alignment_max: 0.5, ..dense };
        let fit = match size {
            SuiteSize::S5 => PAPER_FIT_5,
            SuiteSize::S20 => PAPER_FIT_20,
        };
        Self {
            target_ring: fit.target_ring,
            target_arc: fit.target_arc,
            start_clearance_m: fit.start_clearance_m,
            target_clearance_m: fit.target_clearance_m,
            route_margin_m: fit.route_margin_m,
            ..common
        }
    }

    /// Half-side of the targets' square (m).
    pub fn ring_half_m(&self) -> f64 {
        self.target_ring * 0.5 * self.side_m
    }

    /// Half-side of the square the obstacles are placed in (m).
    pub fn field_half_m(&self) -> f64 {
        self.field_frac * (self.ring_half_m() - self.target_clearance_m - self.radius)
    }

    /// Validates every field; errors name the field and its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("side_m", self.side_m)?;
        check_positive_at_most("target_ring", self.target_ring, 1.0)?;
        check_positive_at_most("target_arc", self.target_arc, 1.0)?;
        if !(1..=64).contains(&self.targets) {
            return Err(ConfigError::new(
                "targets",
                format!("{} is outside the allowed range 1..=64", self.targets),
            ));
        }
        check_positive_at_most("radius", self.radius, 0.25 * self.side_m)?;
        check_positive_at_most("field_frac", self.field_frac, 1.0)?;
        let half = 0.5 * self.side_m;
        // The vehicle's disc must not start inside an obstacle, nor a target's capture disc
        // lie inside one: both are at most MIN_POINT_CLEARANCE_M in radius.
        check_range("start_clearance_m", self.start_clearance_m, MIN_POINT_CLEARANCE_M, half)?;
        check_range("target_clearance_m", self.target_clearance_m, MIN_POINT_CLEARANCE_M, half)?;
        check_range("static_gap_m", self.static_gap_m, 0.0, half)?;
        check_range("dynamic_static_gap_m", self.dynamic_static_gap_m, 0.0, half)?;
        check_pair("range_len_m", self.range_len_m, 0.0, self.side_m)?;
        check_pair("speed_mps", self.speed_mps, 1e-3, 5.0)?;
        check_range("route_alignment_max", self.route_alignment_max, 0.0, 1.0)?;
        check_range("route_margin_m", self.route_margin_m, 0.0, self.side_m)?;
        if self.field_half_m() <= 0.0 {
            return Err(ConfigError::new(
                "target_clearance_m",
                format!(
                    "leaves no room for obstacles inside the ring (half-side {:.3} m, radius {} m)",
                    self.ring_half_m(),
                    self.radius
                ),
            ));
        }
        Ok(())
    }
}

/// Smallest start and target clearance (m): the capture radius, which also exceeds the
/// default body radius.
pub const MIN_POINT_CLEARANCE_M: f64 = DEFAULT_CAPTURE_RADIUS;

/// The fitted values of one size of the `paper` suite: the best candidates of
/// `trinav calibrate --space configs/calibrate/paper-5.toml,configs/calibrate/paper-20.toml`.
struct PaperFit {
    target_ring: f64,
    target_arc: f64,
    start_clearance_m: f64,
    target_clearance_m: f64,
    route_margin_m: f64,
}

/// 5 x 5 m: targets on the half of a 2.125 m ring that lies ahead, obstacles at least 1.2 m
/// from the start.
const PAPER_FIT_5: PaperFit = PaperFit {
    target_ring: 0.85,
    target_arc: 0.5,
    start_clearance_m: 1.2,
    target_clearance_m: 0.15,
    route_margin_m: 0.5,
};
/// 20 x 20 m: targets all around a 7.2 m ring.
const PAPER_FIT_20: PaperFit = PaperFit {
    target_ring: 0.72,
    target_arc: 1.0,
    start_clearance_m: 0.6,
    target_clearance_m: 0.4,
    route_margin_m: 1.0,
};

fn check_pair(field: &str, (lo, hi): (f64, f64), min: f64, max: f64) -> Result<(), ConfigError> {
    check_range(&format!("{field}[0]"), lo, min, max)?;
    check_range(&format!("{field}[1]"), hi, lo, max)
}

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
    generate(&format!("{suite}-{size}-{level}-{layout_seed}"), rules, ns, nd, &mut rng)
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
        for suite in [Suite::Paper, Suite::Dense] {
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
    fn bad_rules_are_refused_by_name() {
        let ok = SuiteRules::paper(SuiteSize::S5);
        for s in Suite::ALL {
            for size in SuiteSize::ALL {
                if let Some(r) = s.rules(size) {
                    r.validate().unwrap();
                }
            }
        }
        let cases: [(SuiteRules, &str); 6] = [
            (SuiteRules { target_arc: 0.0, ..ok }, "target_arc"),
            (SuiteRules { field_frac: 1.5, ..ok }, "field_frac"),
            (SuiteRules { speed_mps: (0.3, 0.2), ..ok }, "speed_mps[1]"),
            (SuiteRules { route_alignment_max: f64::NAN, ..ok }, "route_alignment_max"),
            (SuiteRules { target_clearance_m: 2.2, ..ok }, "target_clearance_m"),
            (SuiteRules { target_clearance_m: 0.0, ..ok }, "target_clearance_m"),
        ];
        for (r, field) in cases {
            assert_eq!(r.validate().unwrap_err().field, field);
        }
        assert_eq!("dense".parse::<Suite>(), Ok(Suite::Dense));
        assert_eq!(
            "papr".parse::<Suite>().unwrap_err(),
            "unknown suite `papr`; expected one of paper, dense, forest, walls, arena, traffic, mixed"
        );
        assert_eq!("walls".parse::<Suite>(), Ok(Suite::Walls));
    }
}
