//! World families beyond the paper's suite (a generalisation benchmark): `forest`,
//! `walls`, `arena`, `traffic` and `mixed`, each a seeded generator of [`Scenario`]s over
//! the same cell keys as the suite ([`SuiteSize`], [`Level`]) and the same layout seeds.
//!
//! Every family is described by a parameter struct (its [`FamilyRules`] variant) with
//! public fields, a constructor per size, and serde, so an evaluation's manifest records
//! exactly what generated its worlds. What "size" and "level" mean per family is in each
//! struct's docs and in docs/families.md.
//!
//! Every generated world is feasible: it validates as a scenario, its start and targets
//! keep the family's clearances from every obstacle's whole movement range, and every
//! target is reachable from the start on a grid of the static obstacles inflated by the
//! body radius plus [`REACH_MARGIN_M`] ([`crate::reach`]). A draw that fails is redrawn
//! from the same random stream (at most [`ATTEMPTS`] times); if every draw fails, the last
//! one loses its obstacles from the end until it is feasible, so the result is always
//! feasible and always the same for the same seed.

pub mod arena;
pub mod forest;
pub mod traffic;
pub mod walls;

pub use arena::ArenaRules;
pub use forest::ForestRules;
pub use traffic::TrafficRules;
pub use walls::WallsRules;

use crate::obstacle::ObstacleSpec;
use crate::reach::{unreachable_targets, REACH_MARGIN_M};
use crate::scenario::{Scenario, StartPose, Target, DEFAULT_CAPTURE_RADIUS};
use crate::suite::{bit_reversed_order, ring_point, Level, SuiteSize};
use crate::workspace::Workspace;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use trinav_core::{Segment, Shape, Vec2};

/// Draws of a world before the fallback (obstacles dropped from the end) applies.
pub const ATTEMPTS: usize = 50;

/// Bumped whenever a generator's code changes what it draws for the same parameters, so
/// a manifest written by the old generator no longer matches.
pub const GENERATOR_REVISION: u32 = 1;

/// A count per congestion level: none, low, moderate, high.
pub type PerLevel = [usize; 4];

/// The parameters of one family at one size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "family", rename_all = "lowercase")]
pub enum FamilyRules {
    /// Many static cylinders of mixed radii, some movers.
    Forest(ForestRules),
    /// Walls, L-shapes and corridors with gaps inside a walled perimeter.
    Walls(WallsRules),
    /// A small walled room with thin posts.
    Arena(ArenaRules),
    /// Movers and pendulums crossing the routes.
    Traffic(TrafficRules),
    /// One of the other four per layout, drawn uniformly (boxed: it holds all four).
    Mixed(Box<MixedRules>),
}

/// `mixed`: each layout is one of the four other families (uniform draw from the layout's
/// stream), generated with that family's rules of the same size and level from the same
/// stream, so its worlds are not copies of the member family's layouts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixedRules {
    /// Rules of the `forest` member.
    pub forest: ForestRules,
    /// Rules of the `walls` member.
    pub walls: WallsRules,
    /// Rules of the `arena` member.
    pub arena: ArenaRules,
    /// Rules of the `traffic` member.
    pub traffic: TrafficRules,
}

/// Targets on a square ring around the start, as in the suite: `count` targets evenly
/// spaced (seeded offset) over the whole ring, in bit-reversed order so that any first N
/// are spread around it (`eval --targets N` flies the first N).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetRing {
    /// Targets per layout (default 8).
    pub count: usize,
    /// Ring half-side as a fraction of the workspace half-side (default 0.85).
    pub ring: f64,
}

impl Default for TargetRing {
    fn default() -> Self {
        Self { count: 8, ring: 0.85 }
    }
}

impl TargetRing {
    /// Draws the targets of a `side_m` square workspace centred at the origin.
    pub fn place(&self, side_m: f64, rng: &mut ChaCha8Rng) -> Vec<Target> {
        let a = self.ring * 0.5 * side_m;
        let perim = 8.0 * a;
        let n = self.count.max(1);
        let offset = rng.random::<f64>() * perim / n as f64;
        bit_reversed_order(n)
            .into_iter()
            .map(|k| {
                let p = ring_point(a, offset + k as f64 * perim / n as f64);
                Target { x: p.x, y: p.y, radius: DEFAULT_CAPTURE_RADIUS }
            })
            .collect()
    }
}

impl FamilyRules {
    /// The family's name (the suite name on the command line).
    pub fn name(&self) -> &'static str {
        match self {
            FamilyRules::Forest(_) => "forest",
            FamilyRules::Walls(_) => "walls",
            FamilyRules::Arena(_) => "arena",
            FamilyRules::Traffic(_) => "traffic",
            FamilyRules::Mixed(_) => "mixed",
        }
    }

    /// One world of `level` drawn from `rng` (feasible, see the module docs).
    pub fn generate(&self, name: &str, level: Level, rng: &mut ChaCha8Rng) -> Scenario {
        match self {
            FamilyRules::Forest(r) => feasible(name, rng, |rng| r.draw(name, level, rng)),
            FamilyRules::Walls(r) => feasible(name, rng, |rng| r.draw(name, level, rng)),
            FamilyRules::Arena(r) => feasible(name, rng, |rng| r.draw(name, level, rng)),
            FamilyRules::Traffic(r) => feasible(name, rng, |rng| r.draw(name, level, rng)),
            FamilyRules::Mixed(m) => {
                let member = match rng.random_range(0..4u32) {
                    0 => FamilyRules::Forest(m.forest),
                    1 => FamilyRules::Walls(m.walls),
                    2 => FamilyRules::Arena(m.arena),
                    _ => FamilyRules::Traffic(m.traffic),
                };
                member.generate(&format!("{name}-{}", member.name()), level, rng)
            }
        }
    }
}

impl MixedRules {
    /// The members' rules of a size.
    pub fn for_size(size: SuiteSize) -> Self {
        Self {
            forest: ForestRules::for_size(size),
            walls: WallsRules::for_size(size),
            arena: ArenaRules::for_size(size),
            traffic: TrafficRules::for_size(size),
        }
    }
}

/// One draw of a family: the world and whether every obstacle the level asks for was
/// placed.
pub(crate) struct Draw {
    pub scenario: Scenario,
    pub complete: bool,
    /// Obstacles at the front of the list that the fallback must keep (perimeter walls).
    pub fixed: usize,
}

impl Draw {
    /// A world in the `side_m` square centred at the origin, the start at the origin
    /// heading +x, every obstacle free to drop in the fallback.
    pub fn centred_square(
        name: &str,
        side_m: f64,
        targets: Vec<Target>,
        obstacles: Vec<ObstacleSpec>,
        complete: bool,
    ) -> Draw {
        let mut sc = Scenario::empty(
            name,
            Workspace::centred_square(side_m),
            StartPose { x: 0.0, y: 0.0, yaw: 0.0 },
            targets[0],
        );
        sc.targets = targets;
        sc.obstacles = obstacles;
        Draw { scenario: sc, complete, fixed: 0 }
    }
}

/// Draws a placement asks for before giving up on it.
const PLACEMENT_TRIES: usize = 1000;

/// Up to [`PLACEMENT_TRIES`] draws of `candidate` (given what is placed so far); the first
/// it accepts is pushed onto `placed`. `false` when every draw was refused, so the level's
/// count is not met.
pub(crate) fn place_first<T>(placed: &mut Vec<T>, mut candidate: impl FnMut(&[T]) -> Option<T>) -> bool {
    match (0..PLACEMENT_TRIES).find_map(|_| candidate(placed)) {
        Some(x) => {
            placed.push(x);
            true
        }
        None => false,
    }
}

/// Whether a world is feasible: valid, and every target reachable from the start.
pub fn is_feasible(sc: &Scenario) -> bool {
    sc.validate().is_ok() && unreachable_targets(sc, REACH_MARGIN_M).is_empty()
}

/// Draws until a complete, feasible world comes out; see the module docs for the fallback.
fn feasible(name: &str, rng: &mut ChaCha8Rng, mut draw: impl FnMut(&mut ChaCha8Rng) -> Draw) -> Scenario {
    let mut last = None;
    for _ in 0..ATTEMPTS {
        let d = draw(rng);
        if d.complete && is_feasible(&d.scenario) {
            return d.scenario;
        }
        last = Some(d);
    }
    let Some(Draw { mut scenario, fixed, .. }) = last else { unreachable!("ATTEMPTS > 0") };
    while scenario.obstacles.len() > fixed && !is_feasible(&scenario) {
        scenario.obstacles.pop();
    }
    scenario.name = name.to_string();
    scenario
}

/// How far obstacles keep from the start and from every target: surface distance to
/// everything an obstacle ever occupies over its movement range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clearances {
    /// Minimum distance from the start (m).
    pub start_m: f64,
    /// Minimum distance from every target (m).
    pub target_m: f64,
}

impl Clearances {
    /// The keep-out around `start` and `targets`.
    pub(crate) fn around(self, start: Vec2, targets: &[Target]) -> Keepout<'_> {
        Keepout { start, targets, clearances: self }
    }

    /// Half-side of the square a target ring's field of obstacles of radius up to `r_max`
    /// is placed in (m): inside the ring, clear of the targets.
    pub(crate) fn field_half_m(self, ring: &TargetRing, side_m: f64, r_max: f64) -> f64 {
        ring.ring * 0.5 * side_m - self.target_m - r_max
    }
}

/// Where obstacles may not go: clearances around the start and the targets.
pub(crate) struct Keepout<'a> {
    start: Vec2,
    targets: &'a [Target],
    clearances: Clearances,
}

impl Keepout<'_> {
    /// Whether everything `swept` ever occupies keeps the clearances.
    pub fn clear(&self, swept: &Segment) -> bool {
        let s = Shape::Segment(*swept);
        s.surface_distance(self.start) >= self.clearances.start_m
            && self.targets.iter().all(|t| s.surface_distance(t.position()) >= self.clearances.target_m)
    }
}

/// Uniform draw in [lo, hi] (lo when the range is empty, drawing nothing).
pub(crate) fn uniform(rng: &mut ChaCha8Rng, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo {
        lo + rng.random::<f64>() * (hi - lo)
    } else {
        lo
    }
}

/// Surface-to-surface distance between two obstacles' swept capsules.
pub(crate) fn gap(a: &ObstacleSpec, b: &ObstacleSpec) -> f64 {
    let (sa, sb) = (a.swept(), b.swept());
    crate::suite::segment_distance((sa.a, sa.b), (sb.a, sb.b)) - sa.half_thickness - sb.half_thickness
}

/// Four walls of `thickness` just outside the workspace's edges (their inner faces are the
/// edges), as the lab room has: the beams see them, the vehicle hits them before it exits.
pub(crate) fn perimeter_walls(ws: &Workspace, thickness: f64) -> Vec<ObstacleSpec> {
    let t = 0.5 * thickness;
    let (x0, x1, y0, y1) = (ws.x_min - t, ws.x_max + t, ws.y_min - t, ws.y_max + t);
    [((x0, y0), (x0, y1)), ((x1, y0), (x1, y1)), ((x0, y0), (x1, y0)), ((x0, y1), (x1, y1))]
        .into_iter()
        .map(|(a, b)| ObstacleSpec::wall(Vec2::new(a.0, a.1), Vec2::new(b.0, b.1), thickness))
        .collect()
}

/// A fresh stream for a family cell (mirrors the suite's stream layout).
pub(crate) fn cell_rng(code: u64, size: SuiteSize, level: Level, layout_seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(layout_seed);
    rng.set_stream(code << 32 | (size.side_m() as u64) << 8 | level.index() as u64);
    rng
}

/// Counts of a level.
pub(crate) fn at(counts: &PerLevel, level: Level) -> usize {
    counts[level.index()]
}
