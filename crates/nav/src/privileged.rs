//! Privileged features for an asymmetric critic: what the simulator knows and the beams
//! may not show (the true relative positions and velocities of the nearest obstacles and
//! walls, the workspace edges, the true target). Only the critic sees them, during
//! training; the actor keeps its inputs, so a deployed policy is unchanged.

use trinav_core::geometry::closest_point_on_segment;
use trinav_core::{Shape, Vec2};
use trinav_sim::Sim;

/// Obstacles described, nearest surface first.
pub const NEAREST: usize = 4;
/// Numbers per obstacle: present, surface distance, nearest surface point (body x, y),
/// velocity relative to the vehicle (body x, y).
const PER_OBSTACLE: usize = 6;
/// Length of the feature vector: the obstacles, the distances to the four workspace edges,
/// the true target in the body frame.
pub const LEN: usize = NEAREST * PER_OBSTACLE + 4 + 2;
/// Distances are clipped here (m): beyond, nothing changes within an episode's horizon.
const FAR_M: f64 = 5.0;
/// Step of the finite difference that gives an obstacle's velocity (s).
const VEL_DT_S: f64 = 0.05;

/// The nearest point of `shape`'s surface to `p`.
fn nearest_surface_point(shape: &Shape, p: Vec2) -> Vec2 {
    let (centre, radius) = match shape {
        Shape::Circle(c) => (c.c, c.r),
        Shape::Segment(s) => (closest_point_on_segment(p, s.a, s.b), s.half_thickness),
    };
    let d = p - centre;
    let n = d.norm();
    if n > 1e-12 {
        centre + d * (radius / n)
    } else {
        centre
    }
}

/// A representative point that moves with the shape (its centre, or its midpoint).
fn anchor(shape: &Shape) -> Vec2 {
    match shape {
        Shape::Circle(c) => c.c,
        Shape::Segment(s) => (s.a + s.b) * 0.5,
    }
}

/// Writes the features of `sim`'s current state into `out` (length [`LEN`]).
pub fn features(sim: &Sim, out: &mut [f32]) {
    debug_assert_eq!(out.len(), LEN);
    let st = sim.state();
    let p = Vec2::new(st.x, st.y);
    let (c, s) = (st.yaw.cos(), st.yaw.sin());
    let to_body = |v: Vec2| Vec2::new(c * v.x + s * v.y, -s * v.x + c * v.y);
    let vehicle_v = Vec2::new(c * st.u - s * st.v, s * st.u + c * st.v);
    let world = sim.world();
    let t = sim.time();
    let mut near: Vec<(f64, usize)> =
        (0..world.len()).map(|i| (world.shape_at(i, t).surface_distance(p), i)).collect();
    let k = NEAREST.min(near.len());
    if k > 0 && near.len() > k {
        near.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    }
    near.truncate(k);
    near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (slot, f) in out[..NEAREST * PER_OBSTACLE].chunks_exact_mut(PER_OBSTACLE).enumerate() {
        let Some(&(d, i)) = near.get(slot) else {
            f.copy_from_slice(&[0.0, FAR_M as f32, 0.0, 0.0, 0.0, 0.0]);
            continue;
        };
        let now = world.shape_at(i, t);
        let q = to_body(nearest_surface_point(&now, p) - p);
        let v = (anchor(&world.shape_at(i, t + VEL_DT_S)) - anchor(&now)) * (1.0 / VEL_DT_S);
        let rel_v = to_body(v - vehicle_v);
        f.copy_from_slice(&[
            1.0,
            d.min(FAR_M) as f32,
            q.x as f32,
            q.y as f32,
            rel_v.x as f32,
            rel_v.y as f32,
        ]);
    }
    let ws = world.workspace();
    let edges = [p.x - ws.x_min, ws.x_max - p.x, p.y - ws.y_min, ws.y_max - p.y];
    let base = NEAREST * PER_OBSTACLE;
    for (o, e) in out[base..base + 4].iter_mut().zip(edges) {
        *o = e.min(FAR_M) as f32;
    }
    let g = to_body(sim.target() - p);
    out[base + 4] = g.x as f32;
    out[base + 5] = g.y as f32;
}
