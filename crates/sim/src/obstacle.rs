//! Obstacles as data: static cylinders, walls (thick segments) and moving cylinders.
//!
//! Positions are world-frame metres. A moving cylinder's motion is a pure function of
//! time, so any instant can be queried without stepping (the oracle planner relies on it).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use trinav_core::{
    error::{check_finite, check_positive, check_range},
    Circle, ConfigError, Segment, Shape, Vec2,
};

/// Default cylinder radius (m), SPEC section 5.
pub const DEFAULT_CYLINDER_RADIUS: f64 = 0.2;
/// Default average speed of a moving obstacle (m/s), half the UAV speed (SPEC section 5).
pub const DEFAULT_OBSTACLE_SPEED: f64 = 0.25;

/// Smallest pendulum amplitude accepted (m).
pub const MIN_PENDULUM_AMPLITUDE: f64 = 1e-3;

fn default_radius() -> f64 {
    DEFAULT_CYLINDER_RADIUS
}
fn default_speed() -> f64 {
    DEFAULT_OBSTACLE_SPEED
}
fn default_thickness() -> f64 {
    0.1
}

/// How a cylinder moves. Both motions repeat forever and are exact functions of time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Motion {
    /// Back and forth along the segment from the obstacle's (x, y) to (to_x, to_y) at a
    /// constant speed (a triangle wave in arc length). Movement range: that segment.
    Linear {
        /// Far end, world x (m).
        to_x: f64,
        /// Far end, world y (m).
        to_y: f64,
        /// Speed (m/s, > 0, default 0.25); constant, so also the average speed.
        #[serde(default = "default_speed")]
        speed: f64,
        /// Phase as a fraction of the full out-and-back cycle, in [0, 1) (default 0:
        /// starts at (x, y) heading to the far end).
        #[serde(default)]
        phase: f64,
    },
    /// A pendulum seen from above: the horizontal projection of a swinging bob, i.e.
    /// `centre + amplitude * sin(w t + 2 pi phase) * (cos angle, sin angle)`, with `w`
    /// chosen so the average speed equals `speed` (w = pi speed / (2 amplitude)). The
    /// obstacle's (x, y) is the rest point; movement range: centre +- amplitude.
    Pendulum {
        /// Swing direction (rad, CCW from +x, default 0).
        #[serde(default)]
        angle: f64,
        /// Half the swing (m, in [0.001, 100]).
        amplitude: f64,
        /// Average speed over a period (m/s, > 0, default 0.25).
        #[serde(default = "default_speed")]
        speed: f64,
        /// Phase as a fraction of the period, in [0, 1) (default 0: at the rest point,
        /// moving toward +angle).
        #[serde(default)]
        phase: f64,
    },
}

/// One obstacle of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A vertical cylinder (a disc seen from above); static unless `motion` is given.
    Cylinder {
        /// Centre at t = 0 for static and linear motion, rest point for a pendulum: world x (m).
        x: f64,
        /// World y (m).
        y: f64,
        /// Radius (m, in (0, 10], default 0.2).
        #[serde(default = "default_radius")]
        radius: f64,
        /// Motion; absent for a static cylinder.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A static wall: all points within thickness / 2 of the segment (x1, y1)-(x2, y2)
    /// (rounded ends).
    Wall {
        /// First end, world x (m).
        x1: f64,
        /// First end, world y (m).
        y1: f64,
        /// Second end, world x (m).
        x2: f64,
        /// Second end, world y (m).
        y2: f64,
        /// Full thickness (m, in [0, 10], default 0.1).
        #[serde(default = "default_thickness")]
        thickness: f64,
    },
}

impl ObstacleSpec {
    /// A static cylinder.
    pub fn cylinder(x: f64, y: f64, radius: f64) -> Self {
        ObstacleSpec::Cylinder { x, y, radius, motion: None }
    }

    /// A cylinder moving back and forth from (x, y) to `to` at `speed`.
    pub fn linear(x: f64, y: f64, radius: f64, to: Vec2, speed: f64, phase: f64) -> Self {
        ObstacleSpec::Cylinder {
            x,
            y,
            radius,
            motion: Some(Motion::Linear { to_x: to.x, to_y: to.y, speed, phase }),
        }
    }

    /// A static wall of full `thickness` between two points.
    pub fn wall(a: Vec2, b: Vec2, thickness: f64) -> Self {
        ObstacleSpec::Wall { x1: a.x, y1: a.y, x2: b.x, y2: b.y, thickness }
    }

    /// Whether the obstacle moves.
    pub fn is_dynamic(&self) -> bool {
        matches!(self, ObstacleSpec::Cylinder { motion: Some(_), .. })
    }

    /// The obstacle's radius (cylinders) or half thickness (walls), m.
    pub fn radius(&self) -> f64 {
        match *self {
            ObstacleSpec::Cylinder { radius, .. } => radius,
            ObstacleSpec::Wall { thickness, .. } => thickness * 0.5,
        }
    }

    /// Centre position at time `t` (s); for a wall, its midpoint.
    pub fn position_at(&self, t: f64) -> Vec2 {
        match *self {
            ObstacleSpec::Cylinder { x, y, motion, .. } => {
                let p0 = Vec2::new(x, y);
                match motion {
                    None => p0,
                    Some(Motion::Linear { to_x, to_y, speed, phase }) => {
                        let d = Vec2::new(to_x, to_y) - p0;
                        let len = d.norm();
                        if len == 0.0 {
                            return p0;
                        }
                        // Arc length along the out-and-back loop of length 2 len.
                        let s = (speed * t + phase * 2.0 * len).rem_euclid(2.0 * len);
                        let a = if s <= len { s } else { 2.0 * len - s };
                        p0 + d * (a / len)
                    }
                    Some(Motion::Pendulum { angle, amplitude, speed, phase }) => {
                        let w = PI * speed / (2.0 * amplitude);
                        let k = amplitude * (w * t + 2.0 * PI * phase).sin();
                        p0 + Vec2::from_angle(angle) * k
                    }
                }
            }
            ObstacleSpec::Wall { x1, y1, x2, y2, .. } => Vec2::new(0.5 * (x1 + x2), 0.5 * (y1 + y2)),
        }
    }

    /// The shape occupied at time `t` (s).
    pub fn shape_at(&self, t: f64) -> Shape {
        match *self {
            ObstacleSpec::Cylinder { radius, .. } => {
                Shape::Circle(Circle { c: self.position_at(t), r: radius })
            }
            ObstacleSpec::Wall { x1, y1, x2, y2, thickness } => Shape::Segment(Segment {
                a: Vec2::new(x1, y1),
                b: Vec2::new(x2, y2),
                half_thickness: 0.5 * thickness,
            }),
        }
    }

    /// End points of the centre's movement range (both equal for a static obstacle; a
    /// wall's own end points for a wall).
    pub fn movement_range(&self) -> (Vec2, Vec2) {
        match *self {
            ObstacleSpec::Cylinder { x, y, motion, .. } => {
                let p0 = Vec2::new(x, y);
                match motion {
                    None => (p0, p0),
                    Some(Motion::Linear { to_x, to_y, .. }) => (p0, Vec2::new(to_x, to_y)),
                    Some(Motion::Pendulum { angle, amplitude, .. }) => {
                        let d = Vec2::from_angle(angle) * amplitude;
                        (p0 - d, p0 + d)
                    }
                }
            }
            ObstacleSpec::Wall { x1, y1, x2, y2, .. } => (Vec2::new(x1, y1), Vec2::new(x2, y2)),
        }
    }

    /// Everything the obstacle ever occupies: the capsule around its movement range.
    pub fn swept(&self) -> Segment {
        let (a, b) = self.movement_range();
        Segment { a, b, half_thickness: self.radius() }
    }

    /// Validates values; `field` is the path used in errors (e.g. `obstacles[2]`).
    pub fn validate(&self, field: &str) -> Result<(), ConfigError> {
        let f = |k: &str| format!("{field}.{k}");
        match *self {
            ObstacleSpec::Cylinder { x, y, radius, motion } => {
                check_finite(&f("x"), x)?;
                check_finite(&f("y"), y)?;
                check_positive(&f("radius"), radius)?;
                check_range(&f("radius"), radius, 0.0, 10.0)?;
                match motion {
                    None => {}
                    Some(Motion::Linear { to_x, to_y, speed, phase }) => {
                        check_finite(&f("motion.to_x"), to_x)?;
                        check_finite(&f("motion.to_y"), to_y)?;
                        check_positive(&f("motion.speed"), speed)?;
                        check_range(&f("motion.speed"), speed, 0.0, 20.0)?;
                        check_phase(&f("motion.phase"), phase)?;
                        if to_x == x && to_y == y {
                            return Err(ConfigError::new(
                                f("motion.to_x"),
                                "the far end must differ from the start (x, y); omit `motion` for a static cylinder",
                            ));
                        }
                    }
                    Some(Motion::Pendulum { angle, amplitude, speed, phase }) => {
                        check_range(&f("motion.angle"), angle, -2.0 * PI, 2.0 * PI)?;
                        // The angular rate is pi speed / (2 amplitude): below a millimetre it
                        // overflows to infinity and the position becomes NaN.
                        check_range(&f("motion.amplitude"), amplitude, MIN_PENDULUM_AMPLITUDE, 100.0)?;
                        check_positive(&f("motion.speed"), speed)?;
                        check_range(&f("motion.speed"), speed, 0.0, 20.0)?;
                        check_phase(&f("motion.phase"), phase)?;
                    }
                }
            }
            ObstacleSpec::Wall { x1, y1, x2, y2, thickness } => {
                check_finite(&f("x1"), x1)?;
                check_finite(&f("y1"), y1)?;
                check_finite(&f("x2"), x2)?;
                check_finite(&f("y2"), y2)?;
                check_range(&f("thickness"), thickness, 0.0, 10.0)?;
            }
        }
        Ok(())
    }
}

fn check_phase(field: &str, phase: f64) -> Result<(), ConfigError> {
    if !phase.is_finite() || !(0.0..1.0).contains(&phase) {
        return Err(ConfigError::new(field, format!("{phase} is outside the allowed range [0, 1)")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_motion_follows_segment_at_speed() {
        let o = ObstacleSpec::linear(0.0, 0.0, 0.2, Vec2::new(2.0, 0.0), 0.25, 0.0);
        // Out at 0.25 m/s: 2 m takes 8 s, back by 16 s.
        for (t, x) in [(0.0, 0.0), (4.0, 1.0), (8.0, 2.0), (10.0, 1.5), (16.0, 0.0), (20.0, 1.0)] {
            let p = o.position_at(t);
            assert!((p.x - x).abs() < 1e-12 && p.y == 0.0, "t={t}: {p:?}");
        }
        // Speed: displacement over a short interval away from the turn points.
        let dt = 0.1;
        let v = (o.position_at(3.0 + dt) - o.position_at(3.0)).norm() / dt;
        assert!((v - 0.25).abs() < 1e-12);
        // Phase 0.5 starts at the far end.
        let o2 = ObstacleSpec::linear(0.0, 0.0, 0.2, Vec2::new(2.0, 0.0), 0.25, 0.5);
        assert!((o2.position_at(0.0).x - 2.0).abs() < 1e-12);
    }

    #[test]
    fn pendulum_average_speed_and_range() {
        let o = ObstacleSpec::Cylinder {
            x: 1.0,
            y: 1.0,
            radius: 0.2,
            motion: Some(Motion::Pendulum { angle: PI / 2.0, amplitude: 0.5, speed: 0.25, phase: 0.0 }),
        };
        // Period 2 pi / w = 4 amplitude / speed = 8 s; path length over a period 4 amplitude = 2 m.
        let n = 8000;
        let dt = 8.0 / n as f64;
        let mut len = 0.0;
        let mut ymax: f64 = 0.0;
        for i in 0..n {
            let a = o.position_at(i as f64 * dt);
            let b = o.position_at((i + 1) as f64 * dt);
            len += (b - a).norm();
            ymax = ymax.max(a.y - 1.0);
            assert!((a.x - 1.0).abs() < 1e-12);
        }
        assert!((len / 8.0 - 0.25).abs() < 1e-6, "average speed {}", len / 8.0);
        assert!((ymax - 0.5).abs() < 1e-6);
        let (a, b) = o.movement_range();
        assert!((a.y - 0.5).abs() < 1e-12 && (b.y - 1.5).abs() < 1e-12);
    }
}
