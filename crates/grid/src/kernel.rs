//! [`MarkKernel`]: the truncated, peak-1 Gaussian of a mark, precomputed once.

use alloc::vec;
use alloc::vec::Vec;

/// exp(-d^2 / (2 sigma^2)) on integer cell offsets, separable: the value at offset
/// (di, dj) is `w[di + r] * w[dj + r]`, nonzero only where di^2 + dj^2 <= (truncate sigma)^2.
#[derive(Debug, Clone)]
pub(crate) struct MarkKernel {
    /// Radius r in whole cells.
    pub r: usize,
    /// Symmetric 1-D weights, length 2r + 1, `w[r] = 1`.
    pub w: Vec<f32>,
    /// Per |di| in 0..=r: half-width of the disc row, floor(sqrt(R^2 - di^2)).
    pub half: Vec<usize>,
}

impl MarkKernel {
    pub fn new(sigma_cells: f64, truncate_sigmas: f64) -> Self {
        let rf = truncate_sigmas * sigma_cells;
        let r = libm::floor(rf) as usize;
        let mut w = vec![0.0f32; 2 * r + 1];
        for (k, wk) in w.iter_mut().enumerate() {
            let d = k as f64 - r as f64;
            *wk = libm::exp(-d * d / (2.0 * sigma_cells * sigma_cells)) as f32;
        }
        let half = (0..=r)
            .map(|di| {
                let rem = rf * rf - (di * di) as f64;
                if rem <= 0.0 {
                    0
                } else {
                    (libm::floor(libm::sqrt(rem)) as usize).min(r)
                }
            })
            .collect();
        MarkKernel { r, w, half }
    }
}

/// How a mark value v in (0, 1] is combined into a cell (already scaled by the caller).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Combine {
    /// cell = max(cell, v)
    Max,
    /// cell = min(cell + v, cap)
    SumClamped { cap: f32 },
    /// cell = min(cell, -v) (target valley)
    MinNeg,
    /// cell = -v where v > |cell| (target valley, the stronger mark wins)
    StrongestNeg,
}

/// Applies one row of a mark: `row[k] = combine(row[k], wi * w[k])`.
#[inline]
pub(crate) fn apply_row(row: &mut [f32], w: &[f32], wi: f32, op: Combine) {
    match op {
        Combine::Max => {
            for (c, &wk) in row.iter_mut().zip(w) {
                *c = c.max(wi * wk);
            }
        }
        Combine::SumClamped { cap } => {
            for (c, &wk) in row.iter_mut().zip(w) {
                *c = (*c + wi * wk).min(cap);
            }
        }
        Combine::StrongestNeg => {
            for (c, &wk) in row.iter_mut().zip(w) {
                let v = wi * wk;
                *c = if v > c.abs() { -v } else { *c };
            }
        }
        Combine::MinNeg => {
            for (c, &wk) in row.iter_mut().zip(w) {
                *c = c.min(-(wi * wk));
            }
        }
    }
}
