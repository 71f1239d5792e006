//! [`GridMap`]: the behavior grid map, one type over both modes.

use crate::config::{Aggregation, GridConfig, GridMode, TargetCombine};
use crate::error::GridError;
use crate::faithful::Faithful;
use crate::fast::Fast;
use crate::kernel::{Combine, MarkKernel};
use crate::pose::Pose;
use crate::types::{BeamSample, GridStats};
use alloc::vec;
use alloc::vec::Vec;
use core::cell::Cell;

#[derive(Debug, Clone)]
enum Engine {
    Faithful(Faithful),
    Fast(Fast),
}

/// The behavior grid map G (n x n, robot-centred, heading-aligned: cell (i, j) has i along
/// body x, j along body y, the robot at the continuous centre (n/2, n/2)) and its features
/// g (m x m block reduction, row-major).
///
/// All buffers are allocated in [`GridMap::new`]; [`GridMap::step`] allocates nothing and
/// uses no OS service. Memory: see [`GridMap::memory_bytes`] (faithful: 2 (n+2)^2 floats,
/// 135 KB at n = 128; fast: (ceil(n sqrt 2) + 6)^2 floats plus 24 bytes per store row,
/// 146 KB at n = 128).
#[derive(Debug, Clone)]
pub struct GridMap {
    cfg: GridConfig,
    kernel: MarkKernel,
    /// The target's mark when `target_sigma_cells` differs from `sigma_cells`.
    target_kernel: Option<MarkKernel>,
    engine: Engine,
    features: Vec<f32>,
    /// min / max / argmax of G after the last step, computed on the first
    /// [`GridMap::stats`] call (a planner that reads only the features never pays for it).
    stats: Cell<Option<GridStats>>,
    pose: Option<Pose>,
    /// Whether the target's mark centre fell inside the grid at the last step.
    target_in_grid: bool,
}

impl GridMap {
    /// Validates `cfg` and allocates every buffer. The error names the offending field.
    pub fn new(cfg: GridConfig) -> Result<GridMap, GridError> {
        cfg.validate()?;
        let f = cfg.cells_per_metre();
        let engine = match cfg.mode {
            GridMode::Faithful => Engine::Faithful(Faithful::new(cfg.n, f, cfg.rho)),
            GridMode::Fast => Engine::Fast(Fast::new(cfg.n, f, cfg.rho, cfg.effective_fast_stride())),
        };
        Ok(GridMap {
            kernel: MarkKernel::new(cfg.sigma_cells, cfg.truncate_sigmas),
            target_kernel: cfg
                .target_sigma_cells
                .filter(|&t| t != cfg.sigma_cells)
                .map(|t| MarkKernel::new(t, cfg.truncate_sigmas)),
            features: vec![0.0; cfg.feature_len()],
            cfg,
            engine,
            stats: Cell::new(Some(GridStats::default())),
            pose: None,
            target_in_grid: false,
        })
    }

    /// Empties the grid and places the robot at world pose (x, y, yaw).
    pub fn reset(&mut self, x: f64, y: f64, yaw: f64) {
        let p = Pose::new(x, y, yaw);
        match &mut self.engine {
            Engine::Faithful(g) => g.clear(),
            Engine::Fast(g) => g.reset(p),
        }
        self.features.fill(0.0);
        self.stats.set(Some(GridStats::default()));
        self.pose = Some(p);
        self.target_in_grid = false;
    }

    /// One step at the new world pose (x, y, yaw): update (move by the rigid motion since the
    /// last pose, decay by rho), mark every returned beam (obstacle, body-frame beams) and the
    /// world target (valley) when their centre falls inside the grid, then extract the
    /// features and stats. The first call without [`GridMap::reset`] resets at this pose.
    pub fn step(&mut self, x: f64, y: f64, yaw: f64, beams: &[BeamSample], target: Option<(f64, f64)>) {
        let p1 = Pose::new(x, y, yaw);
        let p0 = match self.pose {
            Some(p) => p,
            None => {
                self.reset(x, y, yaw);
                p1
            }
        };
        match &mut self.engine {
            Engine::Faithful(g) => g.advance(p0, p1),
            Engine::Fast(g) => g.advance(p1),
        }
        self.pose = Some(p1);
        let obstacle = match self.cfg.aggregation {
            Aggregation::Max => Combine::Max,
            Aggregation::SumClamped => Combine::SumClamped { cap: 1.0 },
        };
        for b in beams {
            if let Some((bx, by)) = b.hit_body() {
                self.mark_body(p1, bx, by, obstacle, false);
            }
        }
        self.target_in_grid = false;
        if let Some((tx, ty)) = target {
            let (bx, by) = p1.to_body(tx, ty);
            self.target_in_grid = self.inside(bx, by).is_some();
            let op = match self.cfg.target_combine {
                TargetCombine::Min => Some(Combine::MinNeg),
                TargetCombine::Strongest => Some(Combine::StrongestNeg),
                TargetCombine::None => None,
            };
            if let Some(op) = op {
                self.mark_body(p1, bx, by, op, true);
            }
        }
        let m = self.cfg.reduce_to;
        match &mut self.engine {
            Engine::Faithful(g) => g.extract(m, self.cfg.reduction, &mut self.features),
            Engine::Fast(g) => g.extract(m, self.cfg.reduction, &mut self.features),
        }
        self.stats.set(None);
    }

    /// Body cell coordinates (continuous) of a body point in metres.
    pub fn body_to_cell(&self, bx: f64, by: f64) -> (f64, f64) {
        let h = self.cfg.n as f64 / 2.0;
        let f = self.cfg.cells_per_metre();
        (h + f * bx, h + f * by)
    }

    /// Whether the target's mark centre fell inside the grid at the last step (the check a
    /// mark passes before it is drawn), whatever `target_combine` is: with `none` the map
    /// holds no valley to tell it by.
    pub fn target_in_grid(&self) -> bool {
        self.target_in_grid
    }

    /// Cell coordinates of a body point when its cell lies inside the grid: the paper's
    /// 0 <= mu <= n check (half-open: cell index in [0, n)).
    fn inside(&self, bx: f64, by: f64) -> Option<(f64, f64)> {
        let (u, v) = self.body_to_cell(bx, by);
        let n = self.cfg.n as f64;
        (u >= 0.0 && u < n && v >= 0.0 && v < n).then_some((u, v))
    }

    fn mark_body(&mut self, pose: Pose, bx: f64, by: f64, op: Combine, target: bool) {
        let Some((u, v)) = self.inside(bx, by) else {
            return;
        };
        let kernel = match (&self.target_kernel, target) {
            (Some(k), true) => k,
            _ => &self.kernel,
        };
        match &mut self.engine {
            Engine::Faithful(g) => g.mark(u as usize, v as usize, kernel, op),
            Engine::Fast(g) => {
                let (wx, wy) = pose.to_world(bx, by);
                let (cx, cy) = g.cell_of(wx, wy);
                g.mark(cx, cy, kernel, op);
            }
        }
    }

    /// Features g: m * m values, row-major (row = block along body x), after the last step.
    pub fn features(&self) -> &[f32] {
        &self.features
    }

    /// min(G), max(G) and the body position of the max cell, after the last step.
    /// Computed on the first call after a step (one pass over G), then cached.
    pub fn stats(&self) -> GridStats {
        if let Some(st) = self.stats.get() {
            return st;
        }
        let st = match &self.engine {
            Engine::Faithful(g) => g.stats(),
            Engine::Fast(g) => g.stats(),
        };
        self.stats.set(Some(st));
        st
    }

    /// Writes G (n * n, row-major, i along body x) into `out[..n * n]`. Faithful mode copies
    /// the grid; fast mode samples the store at every cell centre (not needed per step).
    ///
    /// # Panics
    /// If `out.len() < n * n` (a programming error, not user input).
    pub fn full_grid(&mut self, out: &mut [f32]) {
        let nn = self.cfg.n * self.cfg.n;
        assert!(out.len() >= nn, "full_grid: out has {} < n*n = {nn} values", out.len());
        match &self.engine {
            Engine::Faithful(g) => g.full_grid(&mut out[..nn]),
            Engine::Fast(g) => g.full_grid(&mut out[..nn]),
        }
    }

    /// The validated configuration.
    pub fn config(&self) -> &GridConfig {
        &self.cfg
    }

    /// The pose of the last step or reset.
    pub fn pose(&self) -> Option<Pose> {
        self.pose
    }

    /// Bytes held by this map's buffers (grid store, kernel, features).
    pub fn memory_bytes(&self) -> usize {
        let grid = match &self.engine {
            Engine::Faithful(g) => g.bytes(),
            Engine::Fast(g) => g.bytes(),
        };
        let tk = self.target_kernel.as_ref().map_or(0, |k| k.w.len() * 4 + k.half.len() * 8);
        grid + (self.kernel.w.len() + self.features.len()) * 4 + self.kernel.half.len() * 8 + tk
    }
}
