//! `arena`: a small walled room, as real test rooms are (the beams see the walls), with
//! thin posts. The start lies near one end facing roughly along the room, the targets in
//! its far half.

use super::{at, perimeter_walls, place_first, uniform, Clearances, Draw, PerLevel};
use crate::obstacle::ObstacleSpec;
use crate::scenario::{Scenario, StartPose, Target, DEFAULT_CAPTURE_RADIUS};
use crate::suite::{Level, SuiteSize};
use crate::workspace::Workspace;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use trinav_core::Vec2;

/// Parameters of the `arena` family at one size. Size sets the room: its length and width
/// are drawn from [`ArenaRules::room_m`] (5: 1.5-2.5 m, 20: 2.5-4 m), the workspace is the
/// room's floor centred at the origin (not a 5 or 20 m square); level sets the posts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaRules {
    /// Room length (x) and width (y) (m), each uniform in [min, max].
    pub room_m: (f64, f64),
    /// Wall thickness (m, default 0.1); the walls' inner faces are the workspace edges.
    pub thickness_m: f64,
    /// Posts per level (5: 0, 1, 2, 4; 20: 0, 2, 4, 8).
    pub posts: PerLevel,
    /// Post radius (m, default 0.025: 5 cm posts).
    pub post_radius_m: f64,
    /// Targets per layout (default 8).
    pub targets: usize,
    /// Minimum distance from the start and the targets to a wall (m, default 0.3).
    pub wall_clearance_m: f64,
    /// Minimum distance from a post to a wall, and between posts (m, default 0.35).
    pub post_gap_m: f64,
    /// Distances from the start and from every target to a post (m, default 0.4 and 0.2).
    pub clearances: Clearances,
    /// Minimum distance between the start and a target (m, default 0.6).
    pub min_route_m: f64,
    /// Largest start heading away from the room's long axis (rad, default 0.5).
    pub max_start_yaw: f64,
}

impl ArenaRules {
    /// The rules of a size.
    pub fn for_size(size: SuiteSize) -> Self {
        let s5 = Self {
            room_m: (1.5, 2.5),
            thickness_m: 0.1,
            posts: [0, 1, 2, 4],
            post_radius_m: 0.025,
            targets: 8,
            wall_clearance_m: 0.3,
            post_gap_m: 0.35,
            clearances: Clearances { start_m: 0.4, target_m: 0.2 },
            min_route_m: 0.6,
            max_start_yaw: 0.5,
        };
        match size {
            SuiteSize::S5 => s5,
            SuiteSize::S20 => Self { room_m: (2.5, 4.0), posts: [0, 2, 4, 8], ..s5 },
        }
    }

    pub(crate) fn draw(&self, name: &str, level: Level, rng: &mut ChaCha8Rng) -> Draw {
        let (lx, ly) = (uniform(rng, self.room_m), uniform(rng, self.room_m));
        let (hx, hy) = (0.5 * lx, 0.5 * ly);
        let ws = Workspace { x_min: -hx, x_max: hx, y_min: -hy, y_max: hy };
        let w = self.wall_clearance_m;
        let start = Vec2::new(-hx + uniform(rng, (w, w + 0.2)), uniform(rng, (-(hy - w), hy - w)));
        let yaw = uniform(rng, (-self.max_start_yaw, self.max_start_yaw));
        let mut targets = Vec::with_capacity(self.targets);
        let mut complete = true;
        for _ in 0..self.targets {
            complete &= place_first(&mut targets, |_| {
                let p = Vec2::new(uniform(rng, (0.0, hx - w)), uniform(rng, (-(hy - w), hy - w)));
                ((p - start).norm() >= self.min_route_m).then_some(Target {
                    x: p.x,
                    y: p.y,
                    radius: DEFAULT_CAPTURE_RADIUS,
                })
            });
        }
        if targets.is_empty() {
            // Unreachable with the shipped rules (the far half always has room); keeps the
            // world valid if a user's rules leave none.
            targets.push(Target { x: hx - w, y: 0.0, radius: DEFAULT_CAPTURE_RADIUS });
        }
        let keep = self.clearances.around(start, &targets);
        let mut sc = Scenario::empty(name, ws, StartPose { x: start.x, y: start.y, yaw }, targets[0]);
        sc.obstacles = perimeter_walls(&ws, self.thickness_m);
        let fixed = sc.obstacles.len();
        let (r, g) = (self.post_radius_m, self.post_gap_m);
        let (px, py) = (hx - g - r, hy - g - r);
        let mut posts: Vec<Vec2> = Vec::new();
        for _ in 0..at(&self.posts, level) {
            complete &= place_first(&mut posts, |placed| {
                let p = Vec2::new(uniform(rng, (-px, px)), uniform(rng, (-py, py)));
                let o = ObstacleSpec::cylinder(p.x, p.y, r);
                (keep.clear(&o.swept()) && placed.iter().all(|q| (p - *q).norm() >= 2.0 * r + g)).then_some(p)
            });
        }
        sc.targets = targets;
        sc.obstacles.extend(posts.into_iter().map(|p| ObstacleSpec::cylinder(p.x, p.y, r)));
        Draw { scenario: sc, complete, fixed }
    }
}
