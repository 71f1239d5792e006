//! [`Faithful`]: the paper's Algorithms 1 and 2 with the SPEC 7 fixes, on a robot-centred,
//! heading-aligned n x n grid.
//!
//! Update (Alg. 2): every cell of G_{t+1} is the bilinear sample of G_t at the preimage of its
//! centre under the exact rigid motion (translation expressed in the frame of psi_t, rotation
//! psi_{t+1} - psi_t), times rho. Because each step resamples through the exact motion, no
//! sub-cell remainder is dropped and positions do not drift (the paper's floored shift would
//! lose 0.2 cell per step at 0.05 m/step); the only cost is a slight blur (bilinear weights),
//! which never moves a mark's centre.

use crate::kernel::{apply_row, Combine, MarkKernel};
use crate::pose::Pose;
use crate::types::{Extremes, GridStats};
use crate::Reduction;
use crate::FLUSH;
use alloc::vec;
use alloc::vec::Vec;

/// Robot-centred grid, stored with a one-cell zero border ((n + 2)^2 floats, twice, for
/// double buffering) so the bilinear sampler needs no branches inside the grid.
#[derive(Debug, Clone)]
pub(crate) struct Faithful {
    n: usize,
    f: f64,
    rho: f32,
    cur: Vec<f32>,
    next: Vec<f32>,
    /// Column sums of the current block row during extraction (n floats).
    colsum: Vec<f32>,
}

/// Integer j (in [0, n-1]) with lo < a + j b < hi, as an inclusive range (empty: lo > hi).
fn open_interval(a: f64, b: Slope, lo: f64, hi: f64, n: usize) -> (i64, i64) {
    let (jmin, jmax) = if b.b.abs() < 1e-12 {
        if a > lo && a < hi {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            return (1, 0);
        }
    } else {
        let (p, q) = ((lo - a) * b.inv, (hi - a) * b.inv);
        if p < q {
            (p, q)
        } else {
            (q, p)
        }
    };
    // Strict inequalities, shrunk by a hair so rounding never leaves the padded grid.
    let start = floor_f64(jmin + 1e-7) as i64 + 1;
    let end = -floor_f64(-(jmax - 1e-7)) as i64 - 1;
    (start.max(0), end.min(n as i64 - 1))
}

/// floor. With `std` this is the compiler's floor (one `roundsd` where SSE4.1 is enabled,
/// as in the AVX2 build of the update; glibc's `floor` otherwise); the `no_std` build uses
/// libm's software floor.
#[inline(always)]
fn floor_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.floor()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::floor(x)
    }
}

/// One bilinear sample of the padded grid `cur` at p = (ax + jf bx, ay + jf by), times rho,
/// flushed (the per-cell path of the update; indices clamped so it never panics).
#[allow(clippy::too_many_arguments)]
#[inline]
fn sample_cell(
    cur: &[f32],
    np: usize,
    n: usize,
    ax: f64,
    ay: f64,
    bx: f64,
    by: f64,
    jf: f64,
    rho: f32,
) -> f32 {
    let px = (ax + jf * bx) as f32;
    let py = (ay + jf * by) as f32;
    let x0 = (px as usize).min(n);
    let y0 = (py as usize).min(n);
    let fx = px - x0 as f32;
    let fy = py - y0 as f32;
    let base = x0 * np + y0;
    let a = cur[base];
    let b = cur[base + 1];
    let cc = cur[base + np];
    let d = cur[base + np + 1];
    let top = a + fy * (b - a);
    let bot = cc + fy * (d - cc);
    let o = rho * (top + fx * (bot - top));
    if o.abs() < FLUSH {
        0.0
    } else {
        o
    }
}

/// The rigid motion between two poses, as the preimage of G's rows: the centre of output
/// cell (i, j) samples the previous grid at (ax_i + j bx, ay_i + j by), in padded
/// cell-centre coordinates, with (bx, by) = (-sin dpsi, cos dpsi).
#[derive(Debug, Clone, Copy)]
struct Preimage {
    n: usize,
    h: f64,
    /// Translation in the body frame at t, in cells.
    tx: f64,
    ty: f64,
    /// The rows' direction: x = bx = -sin dpsi, y = by = cos dpsi.
    x: Slope,
    y: Slope,
    /// by - 1 = -2 sin^2(dpsi / 2) (without the cancellation): the slope of y0 - j.
    sy: f64,
}

/// The slope b of a line a + j b, shared by every row, with its reciprocal computed once
/// per step (0 when b is 0).
#[derive(Debug, Clone, Copy)]
struct Slope {
    b: f64,
    inv: f64,
}

impl Slope {
    fn new(b: f64) -> Self {
        Slope { b, inv: if b.abs() < 1e-12 { 0.0 } else { 1.0 / b } }
    }
}

impl Preimage {
    fn new(n: usize, f: f64, p0: Pose, p1: Pose) -> Self {
        let (dx, dy) = (p1.x - p0.x, p1.y - p0.y);
        let (s0, c0) = (libm::sin(p0.yaw), libm::cos(p0.yaw));
        let dpsi = p1.yaw - p0.yaw;
        let half = libm::sin(0.5 * dpsi);
        Preimage {
            n,
            h: n as f64 / 2.0,
            tx: f * (c0 * dx + s0 * dy),
            ty: f * (-s0 * dx + c0 * dy),
            x: Slope::new(-libm::sin(dpsi)),
            y: Slope::new(libm::cos(dpsi)),
            sy: -2.0 * half * half,
        }
    }

    /// Direction (bx, by) of every row's preimage line.
    fn direction(&self) -> (f64, f64) {
        (self.x.b, self.y.b)
    }

    /// Origin (ax, ay) of row i's line and the j range [j0, j1] whose samples fall strictly
    /// inside the padded grid (None: the whole row samples outside, i.e. zeros).
    /// p = (h + 0.5) + t + R(dpsi) * (i + 0.5 - h, j + 0.5 - h).
    fn row(&self, i: usize) -> (f64, f64, Option<(usize, usize)>) {
        let (h, bx, by) = (self.h, self.x.b, self.y.b);
        let ui = i as f64 + 0.5 - h;
        let v0 = 0.5 - h;
        let ax = h + 0.5 + self.tx + by * ui + bx * v0;
        let ay = h + 0.5 + self.ty - bx * ui + by * v0;
        let hi = (self.n + 1) as f64;
        let (jx0, jx1) = open_interval(ax, self.x, 0.0, hi, self.n);
        let (jy0, jy1) = open_interval(ay, self.y, 0.0, hi, self.n);
        let (j0, j1) = (jx0.max(jy0), jx1.min(jy1));
        (ax, ay, (j0 <= j1).then_some((j0 as usize, j1 as usize)))
    }
}

impl Faithful {
    pub fn new(n: usize, f: f64, rho: f64) -> Self {
        let np = n + 2;
        Faithful {
            n,
            f,
            rho: rho as f32,
            cur: vec![0.0; np * np],
            next: vec![0.0; np * np],
            colsum: vec![0.0; n],
        }
    }

    pub fn clear(&mut self) {
        self.cur.fill(0.0);
        self.next.fill(0.0);
    }

    /// Algorithm 2: move G from pose `p0` to pose `p1` and decay by rho.
    ///
    /// Each output row samples the previous grid along a straight line (the preimage of the
    /// row under the rigid motion). The row is cut into chunks along which the bilinear
    /// column advances exactly one per cell (`y0 - j` constant; it changes at most once per
    /// row for small rotations) and the bilinear row takes at most two values (`x0` in
    /// {xb, xb + 1}, i.e. up to the second crossing of an integer by x: about `2 / |sin
    /// dpsi|` cells, the whole row for small turns). A chunk reads three source rows as
    /// contiguous slices, interpolates each along y and picks the pair per cell, so there are
    /// no gathers and the loop vectorises. Border chunks use the per-cell sampler. Same
    /// result as [`Faithful::advance_reference`] up to float rounding (tested).
    ///
    /// On x86-64 CPUs with AVX2 (detected at run time, `std` feature) the same code is
    /// compiled 8 lanes wide. It is element-wise IEEE arithmetic without FMA, so both
    /// versions give bit-identical grids (tested).
    pub fn advance(&mut self, p0: Pose, p1: Pose) {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        {
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                unsafe { self.advance_avx2(p0, p1) };
                return;
            }
        }
        self.advance_portable(p0, p1);
    }

    /// [`Faithful::advance`] compiled with AVX2 enabled.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    unsafe fn advance_avx2(&mut self, p0: Pose, p1: Pose) {
        self.advance_chunks(p0, p1);
    }

    /// [`Faithful::advance`] for the compilation target's baseline instruction set.
    fn advance_portable(&mut self, p0: Pose, p1: Pose) {
        self.advance_chunks(p0, p1);
    }

    #[inline(always)]
    fn advance_chunks(&mut self, p0: Pose, p1: Pose) {
        let n = self.n;
        let np = n + 2;
        let pre = Preimage::new(n, self.f, p0, p1);
        let (bx, by) = pre.direction();
        let rho = self.rho;
        let cur = &self.cur;
        // y0 - j follows the line ay + j sy, whose slope is tiny for small rotations.
        let sy = pre.sy;
        let (bxf, syf) = (bx as f32, sy as f32);
        for i in 0..n {
            let (ax, ay, span) = pre.row(i);
            let row = &mut self.next[(i + 1) * np + 1..(i + 1) * np + 1 + n];
            let Some((j0, j1)) = span else {
                row.fill(0.0);
                continue;
            };
            row[..j0].fill(0.0);
            row[j1 + 1..].fill(0.0);
            let mut j = j0;
            while j <= j1 {
                let jf = j as f64;
                let (px, off, xb, e) = chunk(ax, ay, bx, sy, j, j1);
                let len = e - j + 1;
                let (xr, yc) = (xb as i64, j as i64 + off as i64);
                // Index safety net: rows xb ..= xb + 2 and columns yc ..= yc + len must lie
                // in the padded grid; at the far borders fall back to the per-cell sampler.
                if xr < 0 || xr + 2 > (np - 1) as i64 || yc < 0 || yc + len as i64 > (np - 1) as i64 {
                    for (k, out) in row[j..=e].iter_mut().enumerate() {
                        *out = sample_cell(cur, np, n, ax, ay, bx, by, (j + k) as f64, rho);
                    }
                    j = e + 1;
                    continue;
                }
                let b0 = xr as usize * np + yc as usize;
                let r0 = &cur[b0..b0 + len + 1];
                let r1 = &cur[b0 + np..b0 + np + len + 1];
                let r2 = &cur[b0 + 2 * np..b0 + 2 * np + len + 1];
                let fx0 = (px - xb) as f32;
                let fy0 = (ay + jf * sy - off) as f32;
                interpolate_chunk(&mut row[j..=e], [r0, r1, r2], (fx0, fy0), (bxf, syf), rho);
                j = e + 1;
            }
        }
        core::mem::swap(&mut self.cur, &mut self.next);
    }

    /// The per-cell form of [`Faithful::advance`]: one bilinear sample per cell, computed
    /// independently. Slower (no vectorisation); kept as the reference the chunked form is
    /// tested against.
    #[cfg(test)]
    pub fn advance_reference(&mut self, p0: Pose, p1: Pose) {
        let n = self.n;
        let np = n + 2;
        let pre = Preimage::new(n, self.f, p0, p1);
        let (bx, by) = pre.direction();
        for i in 0..n {
            let (ax, ay, span) = pre.row(i);
            let row = &mut self.next[(i + 1) * np + 1..(i + 1) * np + 1 + n];
            row.fill(0.0);
            if let Some((j0, j1)) = span {
                for (j, out) in row.iter_mut().enumerate().take(j1 + 1).skip(j0) {
                    *out = sample_cell(&self.cur, np, n, ax, ay, bx, by, j as f64, self.rho);
                }
            }
        }
        core::mem::swap(&mut self.cur, &mut self.next);
    }

    /// Algorithm 1 for one mark centred on cell (ci, cj) (both in [0, n)), clipped to the grid.
    pub fn mark(&mut self, ci: usize, cj: usize, k: &MarkKernel, op: Combine) {
        let n = self.n as i64;
        let np = self.n + 2;
        let r = k.r as i64;
        let (ci, cj) = (ci as i64, cj as i64);
        for di in -r..=r {
            let i = ci + di;
            if i < 0 || i >= n {
                continue;
            }
            let half = k.half[di.unsigned_abs() as usize] as i64;
            let j0 = (cj - half).max(0);
            let j1 = (cj + half).min(n - 1);
            if j0 > j1 {
                continue;
            }
            let wi = k.w[(di + r) as usize];
            let base = (i as usize + 1) * np + 1;
            let row = &mut self.cur[base + j0 as usize..=base + j1 as usize];
            let w = &k.w[(j0 - cj + r) as usize..=(j1 - cj + r) as usize];
            apply_row(row, w, wi, op);
        }
    }

    /// Interior row i of G.
    #[inline]
    pub fn row(&self, i: usize) -> &[f32] {
        let np = self.n + 2;
        &self.cur[(i + 1) * np + 1..(i + 1) * np + 1 + self.n]
    }

    /// Block-reduces G into `features` (m x m, row-major).
    ///
    /// Block means add rows into per-column sums (element-wise, so vectorised), then each
    /// block's b column sums; a sequential sum over every cell would be latency-bound.
    pub fn extract(&mut self, m: usize, reduction: Reduction, features: &mut [f32]) {
        let n = self.n;
        let np = n + 2;
        let b = n / m;
        for (bi, frow) in features.chunks_exact_mut(m).enumerate().take(m) {
            let rows = (bi * b..bi * b + b).map(|i| &self.cur[(i + 1) * np + 1..(i + 1) * np + 1 + n]);
            match reduction {
                Reduction::Mean => {
                    self.colsum.fill(0.0);
                    for row in rows {
                        for (acc, &v) in self.colsum.iter_mut().zip(row) {
                            *acc += v;
                        }
                    }
                    let inv = 1.0 / (b * b) as f32;
                    for (fv, chunk) in frow.iter_mut().zip(self.colsum.chunks_exact(b)) {
                        *fv = chunk.iter().sum::<f32>() * inv;
                    }
                }
                Reduction::Max => {
                    frow.fill(f32::NEG_INFINITY);
                    for row in rows {
                        for (fv, chunk) in frow.iter_mut().zip(row.chunks_exact(b)) {
                            *fv = chunk.iter().fold(*fv, |a, &v| a.max(v));
                        }
                    }
                }
            }
        }
    }

    /// min(G), max(G) and the body position of the (first, row-major) max cell.
    pub fn stats(&self) -> GridStats {
        let n = self.n;
        let mut e = Extremes::new();
        for i in 0..n {
            e.add_row(self.row(i), i as i64, 0);
        }
        let h = n as f64 / 2.0;
        GridStats {
            min: e.min,
            max: e.max,
            argmax_body: ((e.arg.0 as f64 + 0.5 - h) / self.f, (e.arg.1 as f64 + 0.5 - h) / self.f),
        }
    }

    /// Copies G (n x n, row-major, i along body x) into `out`.
    pub fn full_grid(&self, out: &mut [f32]) {
        for (i, dst) in out.chunks_exact_mut(self.n).enumerate().take(self.n) {
            dst.copy_from_slice(self.row(i));
        }
    }

    pub fn bytes(&self) -> usize {
        (self.cur.len() + self.next.len() + self.colsum.len()) * core::mem::size_of::<f32>()
    }
}

/// The chunk of row cells from `j` that three grid rows serve: `(px, off, xb, e)` with the
/// first cell's preimage x `px`, its column offset `off` (y0 - j), the first of the rows
/// `xb` and the chunk's last cell `e` (in `j..=j1`). The rows serve it while px stays in
/// [xb, xb + 2): up to the second crossing of an integer by x, and while y0 - j stays `off`.
#[inline(always)]
fn chunk(ax: f64, ay: f64, bx: f64, sy: f64, j: usize, j1: usize) -> (f64, f64, f64, usize) {
    let jf = j as f64;
    let px = ax + jf * bx;
    let off = floor_f64(ay + jf * sy);
    let (xb, x_end) = if bx > 0.0 {
        let xb = floor_f64(px);
        (xb, (xb + 2.0 - ax) / bx)
    } else if bx < 0.0 {
        let xb = floor_f64(px) - 1.0;
        (xb, (xb - ax) / bx)
    } else {
        (floor_f64(px), f64::INFINITY)
    };
    let y_end = if sy < 0.0 { (off - ay) / sy } else { f64::INFINITY };
    // The chunk holds the j' < min(x_end, y_end): e = ceil(min) - 1, in [j, j1].
    // At its end rounding may admit one cell whose weight is off by ~1e-12.
    let lim = x_end.min(y_end);
    let e = if lim < (j1 + 1) as f64 {
        ((-floor_f64(-lim)) as i64 - 1).clamp(j as i64, j1 as i64) as usize
    } else {
        j1
    };
    (px, off, xb, e)
}

/// One chunk of a row: each cell the bilinear sample between rows (`rows[0]`,
/// `rows[1]`) or, past the crossing, (`rows[1]`, `rows[2]`), each row one cell longer than
/// `out`; the fractions start at `f0` and step by `step` per cell; times `rho`, flushed.
#[inline(always)]
fn interpolate_chunk(out: &mut [f32], rows: [&[f32]; 3], f0: (f32, f32), step: (f32, f32), rho: f32) {
    let [r0, r1, r2] = rows;
    let ((fx0, fy0), (bxf, syf)) = (f0, step);
    for (k, (((out, (&a0, &b0)), (&a1, &b1)), (&a2, &b2))) in out
        .iter_mut()
        .zip(r0.iter().zip(&r0[1..]))
        .zip(r1.iter().zip(&r1[1..]))
        .zip(r2.iter().zip(&r2[1..]))
        .enumerate()
    {
        // i32 -> f32 converts in SIMD lanes; usize -> f32 does not.
        let kf = k as i32 as f32;
        let fx = fx0 + kf * bxf;
        let fy = fy0 + kf * syf;
        let t0 = a0 + fy * (b0 - a0);
        let t1 = a1 + fy * (b1 - a1);
        let t2 = a2 + fy * (b2 - a2);
        // Cells past the crossing interpolate between rows xb + 1 and xb + 2.
        let hi = fx >= 1.0;
        let u = if hi { t1 } else { t0 };
        let w = if hi { t2 } else { t1 };
        let f = if hi { fx - 1.0 } else { fx };
        let v = rho * (u + f * (w - u));
        // Flush what decayed below FLUSH: subnormal floats are ~100x slower.
        *out = if v.abs() < FLUSH { 0.0 } else { v };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The AVX2 build of the update gives bit-identical grids to the portable build.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[test]
    fn avx2_update_is_bit_identical_to_portable() {
        if !std::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = 128;
        let mut a = Faithful::new(n, 64.0, 0.95);
        for i in 0..n {
            for j in 0..n {
                a.cur[(i + 1) * (n + 2) + j + 1] = rng.random::<f32>() * 2.0 - 1.0;
            }
        }
        let mut b = a.clone();
        let mut p0 = Pose::new(0.0, 0.0, 0.0);
        for k in 0..50 {
            let yaw = p0.yaw + (rng.random::<f64>() * 2.0 - 1.0) * 0.1;
            let p1 = Pose::new(p0.x + 0.05 * yaw.cos(), p0.y + 0.05 * yaw.sin(), yaw);
            // SAFETY: AVX2 support checked above.
            unsafe { a.advance_avx2(p0, p1) };
            b.advance_portable(p0, p1);
            assert!(a.cur.iter().zip(&b.cur).all(|(x, y)| x.to_bits() == y.to_bits()), "step {k}");
            p0 = p1;
        }
    }

    /// The chunked update equals the per-cell bilinear update up to float rounding (the
    /// reference computes sample positions in f32: ~1e-5 cell at n = 256; random cells differ
    /// by up to 2 per cell, a wrong index by O(1)), for
    /// small (flight-like) and large rotations, both signs, and sub-cell and multi-cell moves.
    #[test]
    fn chunked_update_matches_per_cell_reference() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for &(n, f) in &[(32usize, 16.0f64), (128, 64.0), (256, 128.0)] {
            for trial in 0..40 {
                let mut a = Faithful::new(n, f, 0.95);
                for v in a.cur.iter_mut() {
                    *v = rng.random::<f32>() * 2.0 - 1.0;
                }
                // Keep the zero border the invariant requires.
                let np = n + 2;
                for k in 0..np {
                    a.cur[k] = 0.0;
                    a.cur[(np - 1) * np + k] = 0.0;
                    a.cur[k * np] = 0.0;
                    a.cur[k * np + np - 1] = 0.0;
                }
                let mut b = a.clone();
                let big = trial % 4 == 3;
                let dpsi = if big {
                    (rng.random::<f64>() * 2.0 - 1.0) * 3.1
                } else {
                    (rng.random::<f64>() * 2.0 - 1.0) * 0.1
                };
                let step = if trial % 5 == 4 { 0.5 } else { 0.05 };
                let yaw0 = (rng.random::<f64>() * 2.0 - 1.0) * core::f64::consts::PI;
                let p0 = Pose::new(rng.random::<f64>() * 4.0, rng.random::<f64>() * 4.0, yaw0);
                let heading = yaw0 + rng.random::<f64>() * 0.2 - 0.1;
                let p1 = Pose::new(p0.x + step * heading.cos(), p0.y + step * heading.sin(), yaw0 + dpsi);
                a.advance(p0, p1);
                b.advance_reference(p0, p1);
                let worst = a.cur.iter().zip(&b.cur).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
                assert!(worst < 1e-4, "n {n} trial {trial} dpsi {dpsi}: max difference {worst}");
            }
        }
    }
}
