//! The world at one instant: obstacles (static and moving), the workspace, and fast
//! queries (ray casts, disc overlap, clearance) through a uniform-grid broad phase.
//!
//! Every obstacle is binned once by the bounding box of everything it ever occupies (its
//! swept movement range), so the grid never changes while time advances; a moving
//! obstacle's position is evaluated only when a query reaches one of its cells. Ray casts
//! walk the grid cells along the ray (Amanatides-Woo) and stop at the first cell that
//! contains the nearest hit, so their cost depends on the local density, not on the
//! obstacle count.

use crate::{obstacle::ObstacleSpec, workspace::Workspace};
use std::f64::consts::PI;
use trinav_core::{Circle, Segment, Shape, Vec2, WorldOracle};

/// Anything a range beam can be cast against.
pub trait RayCaster {
    /// The first obstacle boundary along the unit ray `o + t d`, if one lies within
    /// `max_range` (inclusive): the obstacle's index (scenario order; ties go to the lowest)
    /// and the distance, 0 when `o` is inside an obstacle.
    fn cast_hit(&self, o: Vec2, d: Vec2, max_range: f64) -> Option<(usize, f64)>;

    /// Distance along the ray to the first obstacle boundary ([`RayCaster::cast_hit`]
    /// without the index).
    fn cast(&self, o: Vec2, d: Vec2, max_range: f64) -> Option<f64> {
        self.cast_hit(o, d, max_range).map(|(_, t)| t)
    }
}

/// Precomputed, time-parametrised form of one obstacle.
#[derive(Debug, Clone, Copy)]
enum Body {
    Static(Shape),
    Linear { p0: Vec2, d: Vec2, len: f64, speed: f64, s0: f64, r: f64 },
    Pendulum { c: Vec2, u: Vec2, amp: f64, w: f64, ph: f64, r: f64 },
}

impl Body {
    fn of(spec: &ObstacleSpec) -> Body {
        use crate::obstacle::Motion;
        match *spec {
            ObstacleSpec::Cylinder {
                x,
                y,
                radius,
                motion: Some(Motion::Linear { to_x, to_y, speed, phase }),
            } => {
                let p0 = Vec2::new(x, y);
                let d = Vec2::new(to_x, to_y) - p0;
                let len = d.norm();
                if len == 0.0 {
                    return Body::Static(spec.shape_at(0.0));
                }
                Body::Linear { p0, d, len, speed, s0: phase * 2.0 * len, r: radius }
            }
            ObstacleSpec::Cylinder {
                x,
                y,
                radius,
                motion: Some(Motion::Pendulum { angle, amplitude, speed, phase }),
            } => Body::Pendulum {
                c: Vec2::new(x, y),
                u: Vec2::from_angle(angle),
                amp: amplitude,
                w: PI * speed / (2.0 * amplitude),
                ph: 2.0 * PI * phase,
                r: radius,
            },
            _ => Body::Static(spec.shape_at(0.0)),
        }
    }

    #[inline]
    fn shape(&self, t: f64) -> Shape {
        match *self {
            Body::Static(s) => s,
            Body::Linear { p0, d, len, speed, s0, r } => {
                // Must match ObstacleSpec::position_at exactly (same operations).
                let s = (speed * t + s0).rem_euclid(2.0 * len);
                let a = if s <= len { s } else { 2.0 * len - s };
                Shape::Circle(Circle { c: p0 + d * (a / len), r })
            }
            Body::Pendulum { c, u, amp, w, ph, r } => {
                let k = amp * (w * t + ph).sin();
                Shape::Circle(Circle { c: c + u * k, r })
            }
        }
    }
}

/// Uniform grid over the obstacles' swept bounding boxes, in compressed-row form.
#[derive(Debug, Clone)]
struct Grid {
    min: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c + 1]` indexes `items` for cell `c = iy * nx + ix`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn build(boxes: &[(Vec2, Vec2)], ws: &Workspace) -> Grid {
        let mut lo = Vec2::new(ws.x_min, ws.y_min);
        let mut hi = Vec2::new(ws.x_max, ws.y_max);
        for (a, b) in boxes {
            lo = Vec2::new(lo.x.min(a.x), lo.y.min(a.y));
            hi = Vec2::new(hi.x.max(b.x), hi.y.max(b.y));
        }
        let (w, h) = ((hi.x - lo.x).max(1e-6), (hi.y - lo.y).max(1e-6));
        // About two obstacles per cell on average, cells between 0.25 m and 4 m, and at
        // most ~1M cells.
        let n = boxes.len().max(1) as f64;
        let mut cell = (2.0 * w * h / n).sqrt().clamp(0.25, 4.0);
        while (w / cell).ceil() * (h / cell).ceil() > 1.0e6 {
            cell *= 2.0;
        }
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        let mut counts = vec![0u32; nx * ny + 1];
        let span = |a: Vec2, b: Vec2| {
            let ix0 = (((a.x - lo.x) / cell).floor().max(0.0) as usize).min(nx - 1);
            let iy0 = (((a.y - lo.y) / cell).floor().max(0.0) as usize).min(ny - 1);
            let ix1 = (((b.x - lo.x) / cell).floor().max(0.0) as usize).min(nx - 1);
            let iy1 = (((b.y - lo.y) / cell).floor().max(0.0) as usize).min(ny - 1);
            (ix0, iy0, ix1, iy1)
        };
        for &(a, b) in boxes {
            let (ix0, iy0, ix1, iy1) = span(a, b);
            for iy in iy0..=iy1 {
                for ix in ix0..=ix1 {
                    counts[iy * nx + ix + 1] += 1;
                }
            }
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; *counts.last().unwrap_or(&0) as usize];
        for (i, &(a, b)) in boxes.iter().enumerate() {
            let (ix0, iy0, ix1, iy1) = span(a, b);
            for iy in iy0..=iy1 {
                for ix in ix0..=ix1 {
                    let c = iy * nx + ix;
                    items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
        Grid { min: lo, cell, nx, ny, start: counts, items }
    }

    #[inline]
    fn cell_items(&self, ix: usize, iy: usize) -> &[u32] {
        let c = iy * self.nx + ix;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

/// Obstacles, workspace and the current time.
#[derive(Debug, Clone)]
pub struct World {
    workspace: Workspace,
    specs: Vec<ObstacleSpec>,
    bodies: Vec<Body>,
    grid: Option<Grid>,
    t: f64,
}

impl World {
    /// Builds the world at t = 0 with the grid broad phase.
    pub fn new(workspace: Workspace, obstacles: &[ObstacleSpec]) -> World {
        let mut w = World {
            workspace,
            specs: obstacles.to_vec(),
            bodies: obstacles.iter().map(Body::of).collect(),
            grid: None,
            t: 0.0,
        };
        w.set_broadphase(true);
        w
    }

    /// Switches the grid broad phase on (default) or off (every query tests every
    /// obstacle; for benchmarks and cross-checks). Results are identical either way.
    pub fn set_broadphase(&mut self, on: bool) {
        self.grid = if on {
            let boxes: Vec<(Vec2, Vec2)> =
                self.specs.iter().map(|s| Shape::Segment(s.swept()).aabb()).collect();
            Some(Grid::build(&boxes, &self.workspace))
        } else {
            None
        };
    }

    /// The workspace.
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// The obstacles as specified.
    pub fn obstacles(&self) -> &[ObstacleSpec] {
        &self.specs
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Moves every obstacle to time `t` (s). Motions are functions of time, so this is O(1).
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
    }

    /// Shape of obstacle `i` at the current time.
    #[inline]
    pub fn shape(&self, i: usize) -> Shape {
        self.bodies[i].shape(self.t)
    }

    /// Shape of obstacle `i` at time `t` (s), whatever the world's current time.
    #[inline]
    pub fn shape_at(&self, i: usize, t: f64) -> Shape {
        self.bodies[i].shape(t)
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// Whether the world has no obstacles.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Appends every obstacle's shape at the current time.
    pub fn shapes(&self, out: &mut Vec<Shape>) {
        out.extend(self.bodies.iter().map(|b| b.shape(self.t)));
    }

    /// Index of an obstacle that a disc of `radius` at `p` touches (surface distance below
    /// `radius`), if any; the lowest index wins when several do.
    pub fn disc_contact(&self, p: Vec2, radius: f64) -> Option<usize> {
        let hit = |i: usize| self.bodies[i].shape(self.t).surface_distance(p) < radius;
        match &self.grid {
            None => (0..self.bodies.len()).find(|&i| hit(i)),
            Some(g) => {
                let ix0 = ((p.x - radius - g.min.x) / g.cell).floor();
                let iy0 = ((p.y - radius - g.min.y) / g.cell).floor();
                let ix1 = ((p.x + radius - g.min.x) / g.cell).floor();
                let iy1 = ((p.y + radius - g.min.y) / g.cell).floor();
                if ix1 < 0.0 || iy1 < 0.0 || ix0 >= g.nx as f64 || iy0 >= g.ny as f64 {
                    return None;
                }
                let ix0 = ix0.max(0.0) as usize;
                let iy0 = iy0.max(0.0) as usize;
                let ix1 = (ix1 as usize).min(g.nx - 1);
                let iy1 = (iy1 as usize).min(g.ny - 1);
                let mut best: Option<usize> = None;
                for iy in iy0..=iy1 {
                    for ix in ix0..=ix1 {
                        for &i in g.cell_items(ix, iy) {
                            let i = i as usize;
                            if best.is_none_or(|b| i < b) && hit(i) {
                                best = Some(i);
                            }
                        }
                    }
                }
                best
            }
        }
    }

    /// Nearest-obstacle distances from `p` at the current time: (to the nearest centre —
    /// circle centre or wall centre line —, to the nearest surface, negative inside).
    /// `None` without obstacles. The two minima may come from different obstacles.
    pub fn clearance(&self, p: Vec2) -> Option<(f64, f64)> {
        if self.bodies.is_empty() {
            return None;
        }
        let mut c = f64::INFINITY;
        let mut s = f64::INFINITY;
        for b in &self.bodies {
            let sh = b.shape(self.t);
            c = c.min(sh.centre_distance(p));
            s = s.min(sh.surface_distance(p));
        }
        Some((c, s))
    }

    /// Keeps the nearer of `best` = (index, distance) and body `i`'s hit, if any (lower
    /// index on a tie). No hit yet is (usize::MAX, infinity).
    #[inline]
    fn nearer(&self, best: &mut (usize, f64), i: usize, o: Vec2, d: Vec2) {
        if let Some(t) = self.bodies[i].shape(self.t).ray_cast(o, d) {
            if t < best.1 || (t == best.1 && i < best.0) {
                *best = (i, t);
            }
        }
    }

    fn cast_brute(&self, o: Vec2, d: Vec2) -> (usize, f64) {
        let mut best = NO_HIT;
        for i in 0..self.bodies.len() {
            self.nearer(&mut best, i, o, d);
        }
        best
    }

    fn cast_grid(&self, g: &Grid, o: Vec2, d: Vec2, max_range: f64) -> (usize, f64) {
        // Clip the ray to the grid's box.
        let hi = Vec2::new(g.min.x + g.cell * g.nx as f64, g.min.y + g.cell * g.ny as f64);
        let mut t0 = 0.0f64;
        let mut t1 = max_range;
        for (oc, dc, lo, hi) in [(o.x, d.x, g.min.x, hi.x), (o.y, d.y, g.min.y, hi.y)] {
            if dc == 0.0 {
                if oc < lo || oc > hi {
                    return NO_HIT;
                }
            } else {
                let (mut a, mut b) = ((lo - oc) / dc, (hi - oc) / dc);
                if a > b {
                    std::mem::swap(&mut a, &mut b);
                }
                t0 = t0.max(a);
                t1 = t1.min(b);
            }
        }
        if t0 > t1 {
            return NO_HIT;
        }
        let p = o + d * t0;
        let mut ix = (((p.x - g.min.x) / g.cell).floor().max(0.0) as usize).min(g.nx - 1);
        let mut iy = (((p.y - g.min.y) / g.cell).floor().max(0.0) as usize).min(g.ny - 1);
        let (sx, mut tmx, dtx) = axis(o.x, d.x, g.min.x, g.cell, ix);
        let (sy, mut tmy, dty) = axis(o.y, d.y, g.min.y, g.cell, iy);
        let mut best = NO_HIT;
        loop {
            for &i in g.cell_items(ix, iy) {
                self.nearer(&mut best, i as usize, o, d);
            }
            let exit = tmx.min(tmy);
            if best.1 <= exit || exit > t1 {
                break;
            }
            if tmx < tmy {
                if (sx < 0 && ix == 0) || (sx > 0 && ix + 1 >= g.nx) {
                    break;
                }
                ix = (ix as isize + sx) as usize;
                tmx += dtx;
            } else {
                if (sy < 0 && iy == 0) || (sy > 0 && iy + 1 >= g.ny) {
                    break;
                }
                iy = (iy as isize + sy) as usize;
                tmy += dty;
            }
        }
        best
    }
}

/// A ray cast that has hit nothing (yet): (no index, infinite distance).
const NO_HIT: (usize, f64) = (usize::MAX, f64::INFINITY);

/// DDA set-up along one axis: (step, t of the next cell boundary, t per cell).
#[inline]
fn axis(o: f64, d: f64, min: f64, cell: f64, i: usize) -> (isize, f64, f64) {
    if d > 0.0 {
        (1, (min + (i + 1) as f64 * cell - o) / d, cell / d)
    } else if d < 0.0 {
        (-1, (min + i as f64 * cell - o) / d, -cell / d)
    } else {
        (0, f64::INFINITY, f64::INFINITY)
    }
}

impl RayCaster for World {
    fn cast_hit(&self, o: Vec2, d: Vec2, max_range: f64) -> Option<(usize, f64)> {
        let (i, t) = match &self.grid {
            None => self.cast_brute(o, d),
            Some(g) => self.cast_grid(g, o, d, max_range),
        };
        (t <= max_range).then_some((i, t))
    }
}

impl WorldOracle for World {
    fn shapes_at(&self, t: f64, out: &mut Vec<Shape>) {
        out.extend(self.bodies.iter().map(|b| b.shape(t)));
    }
}

/// Convenience: a static segment shape (used by tests and generators).
pub fn wall_shape(a: Vec2, b: Vec2, thickness: f64) -> Shape {
    Shape::Segment(Segment { a, b, half_thickness: 0.5 * thickness })
}
