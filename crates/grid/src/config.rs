//! [`GridConfig`]: every parameter of the behavior grid map, with the paper's defaults.

use crate::error::GridError;
use alloc::format;

/// How obstacle marks combine with what a cell already holds (SPEC 7, the paper's F).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
pub enum Aggregation {
    /// Cell-wise maximum (default; the paper's example of F).
    #[default]
    Max,
    /// Cell-wise sum, clamped to at most 1 (`"sum-clamped"`).
    #[cfg_attr(feature = "std", serde(alias = "sum_clamped"))]
    SumClamped,
}

/// How the target's mark (a valley, -exp(...)) combines with what a cell already holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
pub enum TargetCombine {
    /// cell = min(cell, -v) (default; SPEC 7 literally). Every obstacle hill within the
    /// mark's truncation radius of the target is replaced by the valley's tail.
    #[default]
    Min,
    /// The stronger mark wins: cell = -v where v > |cell|, else unchanged (beyond the
    /// paper). Same as `min` wherever the cell holds no obstacle; keeps obstacle hills that
    /// are stronger than the valley's tail near the target.
    Strongest,
    /// The target is not marked (beyond the paper): the map holds obstacles only, and the
    /// policy learns of the target from l and Psi alone. The navigation reward then tells
    /// "target in the grid" geometrically (trinav-nav's observer), not from min(G) < 0.
    None,
}

/// Block reduction from G (n x n) to the features g (m x m).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
pub enum Reduction {
    /// Block mean (default; the paper, after scikit-image `block_reduce`).
    #[default]
    Mean,
    /// Block maximum.
    Max,
}

/// Which implementation maintains the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum GridMode {
    /// Algorithms 1 and 2 with the SPEC fixes: the robot-centred, heading-aligned grid is
    /// resampled (bilinear) through the exact rigid motion every step and multiplied by rho.
    #[default]
    Faithful,
    /// World-anchored ring store that scrolls by whole cells, lazy decay through one global
    /// scale factor, rotation only at extraction (only the sampled cells). Same features as
    /// `Faithful` within the tolerance stated in `docs/grid-map.md`.
    Fast,
}

/// Parameters of the behavior grid map (SPEC section 7). `Default` is the paper:
/// n = 128, 2 x 2 m, sigma 16 cells, rho 0.95, 8 x 8 block mean, faithful mode.
///
/// TOML example (every field optional; unknown fields are an error):
/// ```toml
/// n = 128
/// coverage_m = 2.0
/// sigma_cells = 16.0
/// rho = 0.95
/// aggregation = "max"        # or "sum-clamped"
/// truncate_sigmas = 3.0
/// reduce_to = 8
/// reduction = "mean"         # or "max"
/// mode = "faithful"          # or "fast"
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(deny_unknown_fields, default))]
pub struct GridConfig {
    /// Cells per side of G, in [2, 4096] (default: `128`).
    pub n: usize,
    /// Side length of the square area G covers, metres, in (0, 1000] (default: `2.0`).
    /// The scale factor is f = n / coverage_m cells per metre.
    pub coverage_m: f64,
    /// Standard deviation of a mark, in cells, in (0, n] (default: `16.0`).
    pub sigma_cells: f64,
    /// Forgetting factor applied to every cell each step, in (0, 1) (default: `0.95`).
    pub rho: f64,
    /// How obstacle marks combine (default: `max`).
    pub aggregation: Aggregation,
    /// How the target's valley combines (default: `min`, SPEC 7).
    pub target_combine: TargetCombine,
    /// Standard deviation of the target's mark, in cells, in (0, sigma_cells] (beyond the
    /// paper; default: absent, the obstacles' `sigma_cells`). A narrower valley keeps the
    /// min rule from erasing obstacles near the target (docs/grid-map.md).
    #[cfg_attr(feature = "std", serde(skip_serializing_if = "Option::is_none"))]
    pub target_sigma_cells: Option<f64>,
    /// Marks are cut to zero beyond this many sigmas, in (0, 10] (default: `3.0`).
    pub truncate_sigmas: f64,
    /// Side m of the feature map g, in [1, n], n must be a multiple of m (default: `8`).
    pub reduce_to: usize,
    /// Block reduction operator (default: `mean`).
    pub reduction: Reduction,
    /// Implementation (default: `faithful`).
    pub mode: GridMode,
    /// Fast mode only: spacing, in cells, of the points sampled inside each block at
    /// extraction; must divide n / m; `0` picks automatically: 1 for `reduction = max`, else
    /// the largest power of two dividing n / m that is at most max(1, sigma_cells / 4)
    /// (default: `0`). `1` samples
    /// every cell centre (exact block reduction of the rotated store).
    pub fast_sample_stride: usize,
}

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig {
            n: 128,
            coverage_m: 2.0,
            sigma_cells: 16.0,
            rho: 0.95,
            aggregation: Aggregation::Max,
            target_combine: TargetCombine::Min,
            target_sigma_cells: None,
            truncate_sigmas: 3.0,
            reduce_to: 8,
            reduction: Reduction::Mean,
            mode: GridMode::Faithful,
            fast_sample_stride: 0,
        }
    }
}

impl GridConfig {
    /// The paper's configuration at another resolution: n cells, sigma in cells (the
    /// paper's pairs are 32/4, 128/16, 256/32), everything else default.
    pub fn with_resolution(n: usize, sigma_cells: f64) -> Self {
        GridConfig { n, sigma_cells, ..GridConfig::default() }
    }

    /// Scale factor f: cells per metre.
    pub fn cells_per_metre(&self) -> f64 {
        self.n as f64 / self.coverage_m
    }

    /// Cells per block side, n / m.
    pub fn block(&self) -> usize {
        self.n / self.reduce_to
    }

    /// Number of features, m * m.
    pub fn feature_len(&self) -> usize {
        self.reduce_to * self.reduce_to
    }

    /// Truncation radius of a mark in whole cells: floor(truncate_sigmas * sigma_cells).
    pub fn mark_radius_cells(&self) -> usize {
        libm::floor(self.truncate_sigmas * self.sigma_cells) as usize
    }

    /// Sampling stride the fast mode uses at extraction (resolves `fast_sample_stride = 0`).
    pub fn effective_fast_stride(&self) -> usize {
        if self.fast_sample_stride != 0 {
            return self.fast_sample_stride;
        }
        // A block maximum can sit on a thin sliver (e.g. where the target's min cut an
        // obstacle hill): sample every cell.
        if self.reduction == Reduction::Max {
            return 1;
        }
        let b = self.block().max(1);
        let limit = libm::floor(self.sigma_cells / 4.0).max(1.0) as usize;
        let mut s = 1;
        while s * 2 <= limit && b.is_multiple_of(s * 2) {
            s *= 2;
        }
        s
    }

    /// Checks every field; the error names the first offending field and its allowed range.
    pub fn validate(&self) -> Result<(), GridError> {
        if !(2..=4096).contains(&self.n) {
            return Err(GridError::new("n", format!("must be in [2, 4096], got {}", self.n)));
        }
        if !(self.coverage_m.is_finite() && self.coverage_m > 0.0 && self.coverage_m <= 1000.0) {
            return Err(GridError::new(
                "coverage_m",
                format!("must be in (0, 1000] metres, got {}", self.coverage_m),
            ));
        }
        if !(self.sigma_cells.is_finite() && self.sigma_cells > 0.0 && self.sigma_cells <= self.n as f64) {
            return Err(GridError::new(
                "sigma_cells",
                format!("must be in (0, n = {}] cells, got {}", self.n, self.sigma_cells),
            ));
        }
        if let Some(t) = self.target_sigma_cells {
            if !(t.is_finite() && t > 0.0 && t <= self.sigma_cells) {
                return Err(GridError::new(
                    "target_sigma_cells",
                    format!("must be in (0, sigma_cells = {}] cells, got {t}", self.sigma_cells),
                ));
            }
        }
        if !(self.rho.is_finite() && self.rho > 0.0 && self.rho < 1.0) {
            return Err(GridError::new("rho", format!("must be in (0, 1), got {}", self.rho)));
        }
        if !(self.truncate_sigmas.is_finite() && self.truncate_sigmas > 0.0 && self.truncate_sigmas <= 10.0) {
            return Err(GridError::new(
                "truncate_sigmas",
                format!("must be in (0, 10], got {}", self.truncate_sigmas),
            ));
        }
        if self.reduce_to == 0 || self.reduce_to > self.n {
            return Err(GridError::new(
                "reduce_to",
                format!("must be in [1, n = {}], got {}", self.n, self.reduce_to),
            ));
        }
        if !self.n.is_multiple_of(self.reduce_to) {
            return Err(GridError::new(
                "reduce_to",
                format!("n = {} must be a multiple of reduce_to = {}", self.n, self.reduce_to),
            ));
        }
        if self.fast_sample_stride != 0 && !self.block().is_multiple_of(self.fast_sample_stride) {
            return Err(GridError::new(
                "fast_sample_stride",
                format!(
                    "must be 0 (auto) or divide n / reduce_to = {}, got {}",
                    self.block(),
                    self.fast_sample_stride
                ),
            ));
        }
        Ok(())
    }

    /// Parses a TOML document and validates it (std only). Unknown fields are an error
    /// naming the field; missing fields take their default.
    #[cfg(feature = "std")]
    pub fn from_toml_str(s: &str) -> Result<GridConfig, GridError> {
        let cfg: GridConfig = toml::from_str(s)
            .map_err(|e| GridError::new("grid config", format!("cannot parse TOML: {e}")))?;
        cfg.validate()?;
        Ok(cfg)
    }
}
