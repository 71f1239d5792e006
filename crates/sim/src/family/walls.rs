//! `walls`: straight walls with a door, L-shapes and open-ended corridors, axis-aligned,
//! inside a walled perimeter (the beams see it; the vehicle hits it before it could exit).
//!
//! No dead ends the vehicle cannot turn out of: the vehicle turns on a circle of radius
//! speed / r_max (0.5 m with the defaults), so it needs about 1.14 m (diameter plus its
//! body) to turn round. Pieces keep [`WallsRules::spacing_m`] (1.3 m) from each other, so
//! the space between two pieces is always wide enough to turn in; a corridor is at least
//! that wide and open at both ends; an L is open on two sides; and the channels between a
//! piece and the perimeter ([`WallsRules::boundary_gap_m`], 0.8 m) are open at both ends.

use super::{at, perimeter_walls, place_first, uniform, Clearances, Draw, PerLevel, TargetRing};
use crate::obstacle::ObstacleSpec;
use crate::scenario::{Scenario, StartPose};
use crate::suite::{segment_distance, Level, SuiteSize};
use crate::workspace::Workspace;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use trinav_core::Vec2;

/// Parameters of the `walls` family at one size. Size sets the workspace (5 or 20 m
/// square), the pieces' lengths and counts; level sets the number of pieces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsRules {
    /// Side of the square workspace centred at the origin (m; 5 or 20).
    pub side_m: f64,
    /// The targets.
    pub targets: TargetRing,
    /// Pieces per level (5 m: 0, 1, 2, 3; 20 m: 0, 6, 12, 18), each a wall with a door, an
    /// L or a corridor (uniform choice).
    pub pieces: PerLevel,
    /// Arm length (m), uniform: an L's arms, half a door wall's or a corridor's length
    /// (5 m: 0.8-1.6; 20 m: 1.5-4).
    pub arm_m: (f64, f64),
    /// Door width of a wall with a door (m, uniform, default 0.6-1.0).
    pub door_m: (f64, f64),
    /// Clear width of a corridor (m, uniform, default 1.3-1.8).
    pub corridor_m: (f64, f64),
    /// Wall thickness (m, default 0.1).
    pub thickness_m: f64,
    /// Minimum surface distance between two pieces (m, default 1.3: room to turn round).
    pub spacing_m: f64,
    /// Minimum distance from a piece to the workspace edge, where the perimeter wall's
    /// inner face is (m, default 0.8).
    pub boundary_gap_m: f64,
    /// Distances from the start and from every target to any wall (m, default 1.0 and 0.4;
    /// the start's: a wall across the start heading needs the turn radius, 0.5 m, plus the
    /// body, the wall's half thickness and the yaw-rate lag; at 0.6 m the oracle hit such
    /// walls within 1.3 s).
    pub clearances: Clearances,
    /// Whether the perimeter is walled (default true).
    pub perimeter: bool,
}

impl WallsRules {
    /// The rules of a size.
    pub fn for_size(size: SuiteSize) -> Self {
        let s5 = Self {
            side_m: 5.0,
            targets: TargetRing::default(),
            pieces: [0, 1, 2, 3],
            arm_m: (0.8, 1.6),
            door_m: (0.6, 1.0),
            corridor_m: (1.3, 1.8),
            thickness_m: 0.1,
            spacing_m: 1.3,
            boundary_gap_m: 0.8,
            clearances: Clearances { start_m: 1.0, target_m: 0.4 },
            perimeter: true,
        };
        match size {
            SuiteSize::S5 => s5,
            SuiteSize::S20 => Self { side_m: 20.0, pieces: [0, 6, 12, 18], arm_m: (1.5, 4.0), ..s5 },
        }
    }

    /// The segments of one piece, or `None` when the draw is degenerate.
    fn piece(&self, rng: &mut ChaCha8Rng, half: f64) -> Vec<(Vec2, Vec2)> {
        let c = Vec2::new(uniform(rng, (-half, half)), uniform(rng, (-half, half)));
        let d = Vec2::from_angle(rng.random_range(0..4u32) as f64 * FRAC_PI_2);
        let n = Vec2::new(-d.y, d.x);
        match rng.random_range(0..3u32) {
            0 => {
                // A wall with a door somewhere in its middle part.
                let len = 2.0 * uniform(rng, self.arm_m);
                let door = uniform(rng, self.door_m);
                let at = uniform(rng, (0.3, 0.7)) * len;
                let a = c - d * (0.5 * len);
                let (l1, l2) = ((at - 0.5 * door).max(0.0), (at + 0.5 * door).min(len));
                let mut v = Vec::new();
                if l1 >= 0.2 {
                    v.push((a, a + d * l1));
                }
                if len - l2 >= 0.2 {
                    v.push((a + d * l2, a + d * len));
                }
                v
            }
            1 => {
                let (a1, a2) = (uniform(rng, self.arm_m), uniform(rng, self.arm_m));
                vec![(c, c + d * a1), (c, c + n * a2)]
            }
            _ => {
                let len = 2.0 * uniform(rng, self.arm_m);
                let off = 0.5 * (uniform(rng, self.corridor_m) + self.thickness_m);
                let a = c - d * (0.5 * len);
                vec![(a + n * off, a + n * off + d * len), (a - n * off, a - n * off + d * len)]
            }
        }
    }

    pub(crate) fn draw(&self, name: &str, level: Level, rng: &mut ChaCha8Rng) -> Draw {
        let targets = self.targets.place(self.side_m, rng);
        let ws = Workspace::centred_square(self.side_m);
        let keep = self.clearances.around(Vec2::new(0.0, 0.0), &targets);
        let t = self.thickness_m;
        let bound = 0.5 * self.side_m - self.boundary_gap_m - 0.5 * t;
        let mut pieces: Vec<Vec<(Vec2, Vec2)>> = Vec::new();
        let mut complete = true;
        for _ in 0..at(&self.pieces, level) {
            complete &= place_first(&mut pieces, |placed| {
                let p = self.piece(rng, bound);
                let inside =
                    p.iter().all(|(a, b)| [a, b].iter().all(|q| q.x.abs() <= bound && q.y.abs() <= bound));
                let clear = p.iter().all(|&(a, b)| keep.clear(&ObstacleSpec::wall(a, b, t).swept()));
                let spaced = placed
                    .iter()
                    .flatten()
                    .all(|&q| p.iter().all(|&s| segment_distance(s, q) - t >= self.spacing_m));
                (!p.is_empty() && inside && clear && spaced).then_some(p)
            });
        }
        let mut sc = Scenario::empty(name, ws, StartPose { x: 0.0, y: 0.0, yaw: 0.0 }, targets[0]);
        sc.targets = targets;
        if self.perimeter {
            sc.obstacles = perimeter_walls(&ws, t);
        }
        let fixed = sc.obstacles.len();
        sc.obstacles.extend(pieces.into_iter().flatten().map(|(a, b)| ObstacleSpec::wall(a, b, t)));
        Draw { scenario: sc, complete, fixed }
    }
}
