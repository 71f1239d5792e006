//! Planar geometry: vectors, circles, thick segments, exact ray casts and distances.

use serde::{Deserialize, Serialize};

/// A 2-D vector (m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
}

impl Vec2 {
    /// Builds a vector.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// Unit vector at angle `a` (rad).
    pub fn from_angle(a: f64) -> Self {
        let (s, c) = a.sin_cos();
        Self::new(c, s)
    }
    /// Dot product.
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z of the cross product.
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Euclidean norm.
    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }
    /// Squared norm.
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
}

impl std::ops::Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl std::ops::Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl std::ops::Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

/// A disc (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Circle {
    /// Centre.
    pub c: Vec2,
    /// Radius (m, > 0).
    pub r: f64,
}

/// A wall: the set of points within `half_thickness` of the segment `a`-`b` (a capsule).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// First end point.
    pub a: Vec2,
    /// Second end point.
    pub b: Vec2,
    /// Half the wall thickness (m, >= 0).
    pub half_thickness: f64,
}

/// An obstacle shape at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// A cylinder seen from above.
    Circle(Circle),
    /// A wall with rounded ends.
    Segment(Segment),
}

/// Smallest t >= 0 at which the ray `o + t d` (|d| = 1) enters the disc; `Some(0)` if `o` is inside.
pub fn ray_circle(o: Vec2, d: Vec2, c: &Circle) -> Option<f64> {
    let m = o - c.c;
    let b = m.dot(d);
    let cc = m.norm2() - c.r * c.r;
    if cc <= 0.0 {
        return Some(0.0);
    }
    if b > 0.0 {
        return None; // outside and pointing away
    }
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    Some(-b - disc.sqrt())
}

/// Closest point parameter on segment a-b to p, in [0, 1].
fn seg_param(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let l2 = ab.norm2();
    if l2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    }
}

/// Point of the segment a-b nearest to p.
pub fn closest_point_on_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    a + (b - a) * seg_param(p, a, b)
}

/// Distance from a point to the segment's centre line.
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    (p - closest_point_on_segment(p, a, b)).norm()
}

/// Smallest t >= 0 at which the ray enters the capsule; `Some(0)` if `o` is inside.
pub fn ray_segment(o: Vec2, d: Vec2, s: &Segment) -> Option<f64> {
    let h = s.half_thickness;
    if point_segment_distance(o, s.a, s.b) <= h {
        return Some(0.0);
    }
    let mut best = f64::INFINITY;
    // End caps.
    for c in [s.a, s.b] {
        if h > 0.0 {
            if let Some(t) = ray_circle(o, d, &Circle { c, r: h }) {
                best = best.min(t);
            }
        }
    }
    // The two long sides (offset lines), or the centre line when h = 0.
    let ab = s.b - s.a;
    let len = ab.norm();
    if len > 0.0 {
        let u = ab * (1.0 / len);
        let n = Vec2::new(-u.y, u.x);
        let offsets: &[f64] = if h > 0.0 { &[1.0, -1.0] } else { &[0.0] };
        for &k in offsets {
            let a = s.a + n * (k * h);
            // Solve o + t d = a + w u.
            let den = d.cross(u);
            if den.abs() < 1e-15 {
                continue;
            }
            let ao = a - o;
            let t = ao.cross(u) / den;
            let w = ao.cross(d) / den;
            if t >= 0.0 && (0.0..=len).contains(&w) {
                best = best.min(t);
            }
        }
    }
    best.is_finite().then_some(best)
}

impl Shape {
    /// Distance along a unit ray to the first contact, if any.
    pub fn ray_cast(&self, o: Vec2, d: Vec2) -> Option<f64> {
        match self {
            Shape::Circle(c) => ray_circle(o, d, c),
            Shape::Segment(s) => ray_segment(o, d, s),
        }
    }

    /// Signed distance from a point to the surface (negative inside).
    pub fn surface_distance(&self, p: Vec2) -> f64 {
        match self {
            Shape::Circle(c) => (p - c.c).norm() - c.r,
            Shape::Segment(s) => point_segment_distance(p, s.a, s.b) - s.half_thickness,
        }
    }

    /// The point of the shape's centre nearest to `p`: the circle's centre, or the nearest
    /// point of the wall's centre line (the direction from `p` to the nearest surface point).
    pub fn nearest_centre_point(&self, p: Vec2) -> Vec2 {
        match self {
            Shape::Circle(c) => c.c,
            Shape::Segment(s) => closest_point_on_segment(p, s.a, s.b),
        }
    }

    /// Distance from a point to the shape's centre (circle centre, or segment centre line).
    pub fn centre_distance(&self, p: Vec2) -> f64 {
        match self {
            Shape::Circle(c) => (p - c.c).norm(),
            Shape::Segment(s) => point_segment_distance(p, s.a, s.b),
        }
    }

    /// Axis-aligned bounding box (min, max).
    pub fn aabb(&self) -> (Vec2, Vec2) {
        match self {
            Shape::Circle(c) => (Vec2::new(c.c.x - c.r, c.c.y - c.r), Vec2::new(c.c.x + c.r, c.c.y + c.r)),
            Shape::Segment(s) => {
                let h = s.half_thickness;
                (
                    Vec2::new(s.a.x.min(s.b.x) - h, s.a.y.min(s.b.y) - h),
                    Vec2::new(s.a.x.max(s.b.x) + h, s.a.y.max(s.b.y) + h),
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_hits() {
        let c = Circle { c: Vec2::new(2.0, 0.0), r: 0.5 };
        assert_eq!(ray_circle(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), &c), Some(1.5));
        // Behind.
        assert_eq!(ray_circle(Vec2::new(0.0, 0.0), Vec2::new(-1.0, 0.0), &c), None);
        // Tangent at y = 0.5.
        let t = ray_circle(Vec2::new(0.0, 0.5), Vec2::new(1.0, 0.0), &c).unwrap();
        assert!((t - 2.0).abs() < 1e-12);
        // Miss.
        assert_eq!(ray_circle(Vec2::new(0.0, 0.51), Vec2::new(1.0, 0.0), &c), None);
        // Inside.
        assert_eq!(ray_circle(Vec2::new(2.1, 0.0), Vec2::new(1.0, 0.0), &c), Some(0.0));
    }

    #[test]
    fn segment_hits() {
        let s = Segment { a: Vec2::new(1.0, -1.0), b: Vec2::new(1.0, 1.0), half_thickness: 0.1 };
        let t = ray_segment(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), &s).unwrap();
        assert!((t - 0.9).abs() < 1e-12);
        // Cap: ray along y = 1.05 hits the round end.
        let t = ray_segment(Vec2::new(0.0, 1.05), Vec2::new(1.0, 0.0), &s).unwrap();
        assert!((t - (1.0 - (0.01f64 - 0.0025).sqrt())).abs() < 1e-12);
        assert_eq!(ray_segment(Vec2::new(0.0, 0.0), Vec2::new(-1.0, 0.0), &s), None);
        let thin = Segment { half_thickness: 0.0, ..s };
        assert!((ray_segment(Vec2::new(0.0, 0.3), Vec2::new(1.0, 0.0), &thin).unwrap() - 1.0).abs() < 1e-12);
    }
}
