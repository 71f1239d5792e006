//! [`Fast`]: world-anchored ring store with lazy decay; rotation happens only at extraction.
//!
//! The store is a world-axis-aligned square of `ns = ceil(n sqrt 2) + 6` cells per side
//! (same cell size 1/f as G) around the robot, addressed modulo `ns` in both axes, so
//! moving the robot "scrolls" the store by whole cells without copying anything. A cell
//! holds `S` with the true value `V = scale * S`; decaying every cell is `scale *= rho`.
//!
//! Invariant: `S` is zero outside the current robot-centred, heading-aligned n x n square
//! (cells whose centre maps into [0, n)^2 in body cell coordinates). Each step zeroes the
//! cells that left the square (per ring row, the difference of the old and new column
//! spans) and marks are clipped to the square, exactly as the faithful grid forgets
//! whatever leaves it. Hence scrolling needs no clearing, and reading the store through
//! the rotated square reproduces the faithful G up to interpolation differences.

use crate::kernel::{apply_row, Combine, MarkKernel};
use crate::pose::Pose;
use crate::types::{Extremes, GridStats};
use crate::Reduction;
use crate::FLUSH;
use alloc::vec;
use alloc::vec::Vec;

#[derive(Debug, Clone, Copy)]
struct Span {
    /// World row X this ring row holds.
    x: i64,
    /// Inclusive world column range inside the square (empty when lo > hi).
    lo: i64,
    hi: i64,
}

const EMPTY: Span = Span { x: i64::MIN, lo: 1, hi: 0 };

/// Renormalise the lazy scale before it gets close to f32 limits.
const MIN_SCALE: f64 = 1e-15;

#[derive(Debug, Clone)]
pub(crate) struct Fast {
    n: usize,
    ns: usize,
    f: f64,
    rho: f64,
    store: Vec<f32>,
    spans: Vec<Span>,
    scale: f64,
    pose: Pose,
    /// World cell of the first ring row/column of the window: [wx0, wx0 + ns).
    wx0: i64,
    wy0: i64,
    /// Ring index of wx0 / wy0.
    offx: usize,
    offy: usize,
    stride: usize,
}

/// floor for the moderate magnitudes used here (no libm call, no division).
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t - 1
    } else {
        t
    }
}

impl Fast {
    pub fn new(n: usize, f: f64, rho: f64, stride: usize) -> Self {
        let ns = libm::ceil(n as f64 * core::f64::consts::SQRT_2) as usize + 6;
        Fast {
            n,
            ns,
            f,
            rho,
            store: vec![0.0; ns * ns],
            spans: vec![EMPTY; ns],
            scale: 1.0,
            pose: Pose::default(),
            wx0: 0,
            wy0: 0,
            offx: 0,
            offy: 0,
            stride,
        }
    }

    pub fn bytes(&self) -> usize {
        self.store.len() * core::mem::size_of::<f32>() + self.spans.len() * core::mem::size_of::<Span>()
    }

    pub fn reset(&mut self, pose: Pose) {
        self.store.fill(0.0);
        self.spans.fill(EMPTY);
        self.scale = 1.0;
        self.place(pose);
    }

    /// Moves the window and the square to `pose`, zeroing what leaves the square.
    fn place(&mut self, pose: Pose) {
        self.pose = pose;
        let ns = self.ns as i64;
        let (fx, fy) = (self.f * pose.x, self.f * pose.y);
        self.wx0 = floor_i64(fx) - ns / 2;
        self.wy0 = floor_i64(fy) - ns / 2;
        self.offx = self.wx0.rem_euclid(ns) as usize;
        self.offy = self.wy0.rem_euclid(ns) as usize;
        let h = self.n as f64 / 2.0;
        let n = self.n as f64;
        let (s, c) = (libm::sin(pose.yaw), libm::cos(pose.yaw));
        for k in 0..ns {
            let x = self.wx0 + k;
            let r = if self.offx + (k as usize) < self.ns {
                self.offx + k as usize
            } else {
                self.offx + k as usize - self.ns
            };
            // Body cell coords of centre (x + 0.5, y + 0.5): u = au + s * wy, v = av + c * wy.
            let ex = x as f64 + 0.5 - fx;
            let au = h + c * ex - s * fy;
            let av = h - s * ex - c * fy;
            let (lo_u, hi_u) = interval(au, s, n);
            let (lo_v, hi_v) = interval(av, c, n);
            let lo = lo_u.max(lo_v);
            let hi = hi_u.min(hi_v);
            // Column y is inside when its centre wy = y + 0.5 lies in [lo, hi).
            let (ylo, yhi) = if lo < hi { (-floor_i64(0.5 - lo), -floor_i64(0.5 - hi) - 1) } else { (1, 0) };
            let new = if ylo <= yhi { Span { x, lo: ylo, hi: yhi } } else { Span { x, lo: 1, hi: 0 } };
            let old = self.spans[r];
            if old.lo <= old.hi {
                if old.x != x || new.lo > new.hi {
                    self.zero(r, old.lo, old.hi);
                } else {
                    if old.lo < new.lo {
                        self.zero(r, old.lo, old.hi.min(new.lo - 1));
                    }
                    if old.hi > new.hi {
                        self.zero(r, old.lo.max(new.hi + 1), old.hi);
                    }
                }
            }
            self.spans[r] = new;
        }
    }

    /// Ring column of world column y (any y within a few windows of the current one).
    #[inline]
    fn ring_y(&self, y: i64) -> usize {
        wrap(y - self.wy0 + self.offy as i64, self.ns as i64)
    }

    /// Ring row of world row x (any x within a few windows of the current one).
    #[inline]
    fn ring_x(&self, x: i64) -> usize {
        wrap(x - self.wx0 + self.offx as i64, self.ns as i64)
    }

    /// Up to two contiguous ring pieces (start, len) covering world columns lo..=hi.
    #[inline]
    fn pieces(&self, lo: i64, hi: i64) -> [(usize, usize); 2] {
        let ns = self.ns;
        let len = (hi - lo + 1) as usize;
        let start = self.ring_y(lo);
        if start + len <= ns {
            [(start, len), (0, 0)]
        } else {
            [(start, ns - start), (0, start + len - ns)]
        }
    }

    fn zero(&mut self, r: usize, lo: i64, hi: i64) {
        if lo > hi {
            return;
        }
        let base = r * self.ns;
        for (st, len) in self.pieces(lo, hi) {
            self.store[base + st..base + st + len].fill(0.0);
        }
    }

    /// Update: decay (lazily) and move to `pose`.
    pub fn advance(&mut self, pose: Pose) {
        self.scale *= self.rho;
        if self.scale < MIN_SCALE {
            let sc = self.scale as f32;
            for r in 0..self.ns {
                let sp = self.spans[r];
                if sp.lo > sp.hi {
                    continue;
                }
                let base = r * self.ns;
                for (st, len) in self.pieces(sp.lo, sp.hi) {
                    self.store[base + st..base + st + len].iter_mut().for_each(|v| {
                        let o = *v * sc;
                        *v = if o.abs() < FLUSH { 0.0 } else { o };
                    });
                }
            }
            self.scale = 1.0;
        }
        self.place(pose);
    }

    /// Marks around world cell (cx, cy), clipped to the current square.
    pub fn mark(&mut self, cx: i64, cy: i64, k: &MarkKernel, op: Combine) {
        let r = k.r as i64;
        let inv = (1.0 / self.scale) as f32;
        let op = match op {
            Combine::SumClamped { cap } => Combine::SumClamped { cap: cap * inv },
            o => o,
        };
        for di in -r..=r {
            let x = cx + di;
            let ri = self.ring_x(x);
            let sp = self.spans[ri];
            if sp.x != x || sp.lo > sp.hi {
                continue;
            }
            let half = k.half[di.unsigned_abs() as usize] as i64;
            let lo = (cy - half).max(sp.lo);
            let hi = (cy + half).min(sp.hi);
            if lo > hi {
                continue;
            }
            let wi = k.w[(di + r) as usize] * inv;
            let base = ri * self.ns;
            let mut y = lo;
            for (st, len) in self.pieces(lo, hi) {
                if len == 0 {
                    continue;
                }
                let ko = (y - cy + r) as usize;
                apply_row(&mut self.store[base + st..base + st + len], &k.w[ko..ko + len], wi, op);
                y += len as i64;
            }
        }
    }

    /// True value of G at body cell coordinates (u, v) (continuous, cell centres at +0.5),
    /// bilinear from the store.
    #[inline]
    fn sample(&self, u: f64, v: f64, s: f64, c: f64) -> f32 {
        let h = self.n as f64 / 2.0;
        let (du, dv) = (u - h, v - h);
        // Cell-centre coordinates in the world grid, relative to the window origin.
        let sx = self.f * self.pose.x + c * du - s * dv - 0.5 - self.wx0 as f64;
        let sy = self.f * self.pose.y + s * du + c * dv - 0.5 - self.wy0 as f64;
        // Inside the window sx, sy >= 0, so truncation is floor; the clamp keeps every
        // index in the store whatever the input.
        let nsu = self.ns;
        let lx = (sx.max(0.0) as usize).min(nsu - 2);
        let ly = (sy.max(0.0) as usize).min(nsu - 2);
        let (fx, fy) = ((sx - lx as f64) as f32, (sy - ly as f64) as f32);
        let wrap = |a: usize| if a >= nsu { a - nsu } else { a };
        let (rx0, rx1) = (wrap(lx + self.offx), wrap(lx + 1 + self.offx));
        let (ry0, ry1) = (wrap(ly + self.offy), wrap(ly + 1 + self.offy));
        let st = &self.store;
        let a = st[rx0 * nsu + ry0];
        let b = st[rx0 * nsu + ry1];
        let cc = st[rx1 * nsu + ry0];
        let d = st[rx1 * nsu + ry1];
        let top = a + fy * (b - a);
        let bot = cc + fy * (d - cc);
        (top + fx * (bot - top)) * self.scale as f32
    }

    /// Features by sampling each block on a lattice of `stride` cells (midpoint rule).
    /// min / max / argmax are [`Fast::stats`], computed only when asked for.
    pub fn extract(&self, m: usize, reduction: Reduction, features: &mut [f32]) {
        let b = self.n / m;
        let st = self.stride;
        let per = b / st;
        let lattice = m * per;
        let (s, c) = (libm::sin(self.pose.yaw), libm::cos(self.pose.yaw));
        let h = self.n as f64 / 2.0;
        let half = 0.5 * st as f64;
        // Sample (p, q) sits at body cell coords (p st + st/2, q st + st/2); its store
        // coordinates (cell-centre space, relative to the window) are affine in p and q.
        let bx = self.f * self.pose.x - self.wx0 as f64 - 0.5 + c * (half - h) - s * (half - h);
        let by = self.f * self.pose.y - self.wy0 as f64 - 0.5 + s * (half - h) + c * (half - h);
        let (dpx, dpy) = ((c * st as f64) as f32, (s * st as f64) as f32);
        let (dqx, dqy) = ((-s * st as f64) as f32, (c * st as f64) as f32);
        let init = match reduction {
            Reduction::Mean => 0.0f32,
            Reduction::Max => f32::NEG_INFINITY,
        };
        features.fill(init);
        let nsu = self.ns;
        let hi = (nsu - 2) as f32;
        let (offx, offy) = (self.offx, self.offy);
        let store = &self.store;
        for p in 0..lattice {
            let bp = p / per; // one division per lattice row, not per sample
            let row = &mut features[bp * m..bp * m + m];
            let ax = bx as f32 + p as f32 * dpx;
            let ay = by as f32 + p as f32 * dpy;
            for (bq, f) in row.iter_mut().enumerate() {
                let mut acc = *f;
                for q in bq * per..bq * per + per {
                    let sx = (ax + q as f32 * dqx).clamp(0.0, hi);
                    let sy = (ay + q as f32 * dqy).clamp(0.0, hi);
                    let (lx, ly) = (sx as usize, sy as usize);
                    let (fx, fy) = (sx - lx as f32, sy - ly as f32);
                    let mut rx0 = lx + offx;
                    if rx0 >= nsu {
                        rx0 -= nsu;
                    }
                    let rx1 = if rx0 + 1 == nsu { 0 } else { rx0 + 1 };
                    let mut ry0 = ly + offy;
                    if ry0 >= nsu {
                        ry0 -= nsu;
                    }
                    let ry1 = if ry0 + 1 == nsu { 0 } else { ry0 + 1 };
                    let (r0, r1) = (rx0 * nsu, rx1 * nsu);
                    let a = store[r0 + ry0];
                    let bb = store[r0 + ry1];
                    let cc = store[r1 + ry0];
                    let d = store[r1 + ry1];
                    let top = a + fy * (bb - a);
                    let bot = cc + fy * (d - cc);
                    let g = top + fx * (bot - top);
                    acc = match reduction {
                        Reduction::Mean => acc + g,
                        Reduction::Max => acc.max(g),
                    };
                }
                *f = acc;
            }
        }
        let scale = self.scale as f32;
        let norm = match reduction {
            Reduction::Mean => scale / (per * per) as f32,
            Reduction::Max => scale,
        };
        features.iter_mut().for_each(|v| *v *= norm);
    }

    /// min / max / argmax over the store cells inside the square.
    pub fn stats(&self) -> GridStats {
        let mut e = Extremes::new();
        let mut any = false;
        for r in 0..self.ns {
            let sp = self.spans[r];
            if sp.lo > sp.hi {
                continue;
            }
            any = true;
            let base = r * self.ns;
            let mut y = sp.lo;
            for (st, len) in self.pieces(sp.lo, sp.hi) {
                if len == 0 {
                    continue;
                }
                e.add_row(&self.store[base + st..base + st + len], sp.x, y);
                y += len as i64;
            }
        }
        if !any {
            return GridStats::default();
        }
        let sc = self.scale as f32;
        let (wx, wy) = ((e.arg.0 as f64 + 0.5) / self.f, (e.arg.1 as f64 + 0.5) / self.f);
        GridStats { min: e.min * sc, max: e.max * sc, argmax_body: self.pose.to_body(wx, wy) }
    }

    /// G (n x n, row-major, i along body x) sampled bilinearly at every cell centre.
    pub fn full_grid(&self, out: &mut [f32]) {
        let (s, c) = (libm::sin(self.pose.yaw), libm::cos(self.pose.yaw));
        for (i, row) in out.chunks_exact_mut(self.n).enumerate().take(self.n) {
            for (j, o) in row.iter_mut().enumerate() {
                *o = self.sample(i as f64 + 0.5, j as f64 + 0.5, s, c);
            }
        }
    }

    /// World cell of a world point.
    pub fn cell_of(&self, wx: f64, wy: f64) -> (i64, i64) {
        (floor_i64(self.f * wx), floor_i64(self.f * wy))
    }
}

/// Range of t with 0 <= a + b t < n, as (lo, hi) (empty when lo >= hi).
fn interval(a: f64, b: f64, n: f64) -> (f64, f64) {
    if b.abs() < 1e-12 {
        if (0.0..n).contains(&a) {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (1.0, 0.0)
        }
    } else {
        let (p, q) = (-a / b, (n - a) / b);
        if p < q {
            (p, q)
        } else {
            (q, p)
        }
    }
}

/// `k` wrapped into `0..ns`, for a `k` within a few windows of that range (cheaper than
/// `rem_euclid` there).
#[inline]
fn wrap(mut k: i64, ns: i64) -> usize {
    while k < 0 {
        k += ns;
    }
    while k >= ns {
        k -= ns;
    }
    k as usize
}
