//! `forest`: many static cylinders of mixed radii (thin trunks to thick ones) and some
//! movers, inside the target ring.

use super::{at, gap, place_first, uniform, Clearances, Draw, PerLevel, TargetRing};
use crate::obstacle::ObstacleSpec;
use crate::suite::{Level, SuiteSize};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use trinav_core::Vec2;

/// Parameters of the `forest` family at one size. Size sets the workspace (5 or 20 m
/// square) and scales the counts by 8 (about the same density per square metre of field);
/// level sets the counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForestRules {
    /// Side of the square workspace centred at the origin (m; 5 or 20).
    pub side_m: f64,
    /// The targets.
    pub targets: TargetRing,
    /// Static cylinders per level (5 m: 0, 4, 8, 12; 20 m: 0, 32, 64, 128).
    pub statics: PerLevel,
    /// Moving cylinders per level (5 m: 0, 1, 2, 3; 20 m: 0, 4, 8, 16).
    pub movers: PerLevel,
    /// Static radius (m): uniform in [min, max] (default 0.05-0.3).
    pub radius_m: (f64, f64),
    /// Movers' radius (m, default 0.15).
    pub mover_radius_m: f64,
    /// Minimum surface gap between obstacles (m, default 0.35: the vehicle's 0.14 m disc
    /// with room on both sides).
    pub gap_m: f64,
    /// Distances from the start and from every target to any obstacle's swept range (m,
    /// default 0.5 and 0.3).
    pub clearances: Clearances,
    /// Movers' movement range length (m): uniform (5 m: 0.5-1.2; 20 m: 1-3).
    pub range_len_m: (f64, f64),
    /// Movers' speed (m/s): uniform (default 0.15-0.35, mean half the UAV's).
    pub speed_mps: (f64, f64),
}

impl ForestRules {
    /// The rules of a size.
    pub fn for_size(size: SuiteSize) -> Self {
        let s5 = Self {
            side_m: 5.0,
            targets: TargetRing::default(),
            statics: [0, 4, 8, 12],
            movers: [0, 1, 2, 3],
            radius_m: (0.05, 0.3),
            mover_radius_m: 0.15,
            gap_m: 0.35,
            clearances: Clearances { start_m: 0.5, target_m: 0.3 },
            range_len_m: (0.5, 1.2),
            speed_mps: (0.15, 0.35),
        };
        match size {
            SuiteSize::S5 => s5,
            SuiteSize::S20 => Self {
                side_m: 20.0,
                statics: [0, 32, 64, 128],
                movers: [0, 4, 8, 16],
                range_len_m: (1.0, 3.0),
                ..s5
            },
        }
    }

    /// Half-side of the square the obstacles are placed in (m): inside the ring, clear of
    /// the targets.
    pub fn field_half_m(&self) -> f64 {
        self.clearances.field_half_m(&self.targets, self.side_m, self.radius_m.1)
    }

    pub(crate) fn draw(&self, name: &str, level: Level, rng: &mut ChaCha8Rng) -> Draw {
        let targets = self.targets.place(self.side_m, rng);
        let keep = self.clearances.around(Vec2::new(0.0, 0.0), &targets);
        let field = self.field_half_m();
        let mut obs: Vec<ObstacleSpec> = Vec::new();
        let mut complete = true;
        for _ in 0..at(&self.statics, level) {
            complete &= place_first(&mut obs, |placed| {
                let c = Vec2::new(uniform(rng, (-field, field)), uniform(rng, (-field, field)));
                let o = ObstacleSpec::cylinder(c.x, c.y, uniform(rng, self.radius_m));
                (keep.clear(&o.swept()) && placed.iter().all(|q| gap(&o, q) >= self.gap_m)).then_some(o)
            });
        }
        let n_static = obs.len();
        let r = self.mover_radius_m;
        for _ in 0..at(&self.movers, level) {
            complete &= place_first(&mut obs, |placed| {
                let c = Vec2::new(uniform(rng, (-field, field)), uniform(rng, (-field, field)));
                let len = uniform(rng, self.range_len_m);
                let to = c + Vec2::from_angle(rng.random::<f64>() * 2.0 * PI) * len;
                let phase = rng.random::<f64>();
                let speed = uniform(rng, self.speed_mps);
                if to.x.abs() > field || to.y.abs() > field {
                    return None;
                }
                let o = ObstacleSpec::linear(c.x, c.y, r, to, speed, phase);
                let clear_static = placed[..n_static].iter().all(|q| gap(&o, q) >= self.gap_m);
                let p0 = o.position_at(0.0);
                let clear_dyn =
                    placed[n_static..].iter().all(|q| (q.position_at(0.0) - p0).norm() >= 2.0 * r);
                (keep.clear(&o.swept()) && clear_static && clear_dyn).then_some(o)
            });
        }
        Draw::centred_square(name, self.side_m, targets, obs, complete)
    }
}
