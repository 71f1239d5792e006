//! `traffic`: moving cylinders and pendulums that cross the routes from the start to the
//! targets, at 0.1-0.5 m/s; no static obstacles.

use super::{at, place_first, uniform, Clearances, Draw, PerLevel, TargetRing};
use crate::obstacle::{Motion, ObstacleSpec};
use crate::scenario::Target;
use crate::suite::{segment_distance, Level, SuiteSize};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use trinav_core::Vec2;

/// Parameters of the `traffic` family at one size. Size sets the workspace (5 or 20 m
/// square), the movement ranges and scales the counts by 4 (as the paper's suite does);
/// level sets the counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrafficRules {
    /// Side of the square workspace centred at the origin (m; 5 or 20).
    pub side_m: f64,
    /// The targets.
    pub targets: TargetRing,
    /// Cylinders moving back and forth along a segment, per level (5 m: 0, 2, 4, 6;
    /// 20 m: 0, 8, 16, 24).
    pub movers: PerLevel,
    /// Pendulums, per level (5 m: 0, 1, 2, 3; 20 m: 0, 4, 8, 12).
    pub pendulums: PerLevel,
    /// Radius (m), uniform (default 0.1-0.25).
    pub radius_m: (f64, f64),
    /// Average speed (m/s), uniform (default 0.1-0.5).
    pub speed_mps: (f64, f64),
    /// Movers' range length (m), uniform (5 m: 0.8-2; 20 m: 1.5-4).
    pub range_len_m: (f64, f64),
    /// Pendulums' amplitude (half swing, m), uniform (5 m: 0.3-0.8; 20 m: 0.5-1.5).
    pub amplitude_m: (f64, f64),
    /// Every obstacle comes within this distance of at least one route, and crosses each
    /// route it comes this near at |cos| <= `crossing_cos_max` (m, default 0.3).
    pub route_margin_m: f64,
    /// Largest |cos| of the angle between a motion and a route it comes near (default 0.5:
    /// crossings at 60 deg or steeper; nothing approaches along a route from behind).
    pub crossing_cos_max: f64,
    /// Distances from the start and from every target to any swept range (m, default 0.6
    /// and 0.3).
    pub clearances: Clearances,
}

impl TrafficRules {
    /// The rules of a size.
    pub fn for_size(size: SuiteSize) -> Self {
        let s5 = Self {
            side_m: 5.0,
            targets: TargetRing::default(),
            movers: [0, 2, 4, 6],
            pendulums: [0, 1, 2, 3],
            radius_m: (0.1, 0.25),
            speed_mps: (0.1, 0.5),
            range_len_m: (0.8, 2.0),
            amplitude_m: (0.3, 0.8),
            route_margin_m: 0.3,
            crossing_cos_max: 0.5,
            clearances: Clearances { start_m: 0.6, target_m: 0.3 },
        };
        match size {
            SuiteSize::S5 => s5,
            SuiteSize::S20 => Self {
                side_m: 20.0,
                movers: [0, 8, 16, 24],
                pendulums: [0, 4, 8, 12],
                range_len_m: (1.5, 4.0),
                amplitude_m: (0.5, 1.5),
                ..s5
            },
        }
    }

    /// Half-side of the square the movement ranges lie in (m).
    pub fn field_half_m(&self) -> f64 {
        self.clearances.field_half_m(&self.targets, self.side_m, self.radius_m.1)
    }

    /// Whether a movement range from `a` to `b` of an obstacle of radius `r` crosses some
    /// route and every route it comes near steeply enough.
    fn crosses(&self, a: Vec2, b: Vec2, r: f64, targets: &[Target]) -> bool {
        let start = Vec2::new(0.0, 0.0);
        let motion = b - a;
        let mut near_any = false;
        for t in targets {
            let route = t.position() - start;
            if segment_distance((a, b), (start, t.position())) - r <= self.route_margin_m {
                near_any = true;
                if motion.dot(route).abs() > self.crossing_cos_max * motion.norm() * route.norm() {
                    return false;
                }
            }
        }
        near_any
    }

    pub(crate) fn draw(&self, name: &str, level: Level, rng: &mut ChaCha8Rng) -> Draw {
        let targets = self.targets.place(self.side_m, rng);
        let keep = self.clearances.around(Vec2::new(0.0, 0.0), &targets);
        let field = self.field_half_m();
        let inside = |p: Vec2| p.x.abs() <= field && p.y.abs() <= field;
        let mut obs: Vec<ObstacleSpec> = Vec::new();
        let mut complete = true;
        let n_movers = at(&self.movers, level);
        for k in 0..n_movers + at(&self.pendulums, level) {
            complete &= place_first(&mut obs, |placed| {
                let c = Vec2::new(uniform(rng, (-field, field)), uniform(rng, (-field, field)));
                let r = uniform(rng, self.radius_m);
                let dir = Vec2::from_angle(rng.random::<f64>() * 2.0 * PI);
                let speed = uniform(rng, self.speed_mps);
                let phase = rng.random::<f64>();
                let o = if k < n_movers {
                    let to = c + dir * uniform(rng, self.range_len_m);
                    ObstacleSpec::linear(c.x, c.y, r, to, speed, phase)
                } else {
                    let amplitude = uniform(rng, self.amplitude_m);
                    let angle = dir.y.atan2(dir.x);
                    let motion = Motion::Pendulum { angle, amplitude, speed, phase };
                    ObstacleSpec::Cylinder { x: c.x, y: c.y, radius: r, motion: Some(motion) }
                };
                let (a, b) = o.movement_range();
                let p0 = o.position_at(0.0);
                let apart = placed.iter().all(|q| (q.position_at(0.0) - p0).norm() >= r + q.radius());
                (inside(a) && inside(b) && keep.clear(&o.swept()) && self.crosses(a, b, r, &targets) && apart)
                    .then_some(o)
            });
        }
        Draw::centred_square(name, self.side_m, targets, obs, complete)
    }
}
