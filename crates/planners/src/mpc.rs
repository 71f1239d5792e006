//! Model predictive control, the paper's primary baseline (SPEC section 10).
//!
//! At every control step the planner optimises the yaw-rate sequence over a receding
//! horizon of `horizon_steps` periods under the same constant-speed unicycle model and the
//! same box bounds `[r_min, r_max]` as the vehicle. The decision vector holds one yaw rate
//! per block of `block_steps` periods (move blocking). The cost is
//!
//! ```text
//! J(z) = sum_k dt [ w_distance |g - p_k|_e + w_heading (1 - cos(psi_k - bearing_k))
//!                   + w_obstacle sum_i max(0, R - |p_k - o_i|)^2 ]
//!        + w_terminal softmin_k(|g - p_k|_e; approach_softness_m)
//!        + sum_j [ dt n_j w_effort z_j^2 + w_smooth (z_j - z_{j-1})^2 ]
//! ```
//!
//! with `|e|_e = sqrt(|e|^2 + eps^2)` (smoothed distance), `softmin(d; tau) =
//! -tau ln sum_k exp(-d_k / tau)` (the closest approach: the terminal distance far from the
//! target, and no incentive to orbit the target near it), `o_i` the world-frame points of
//! the range readings (isolated observations, [`HitMemory`]), `R = obstacle_radius_m`,
//! `z_{-1}` the previous command and `n_j` the number of steps in block `j`. The penalty is
//! continuously differentiable, so the problem is a smooth nonconvex program with box
//! constraints, solved by PANOC (optimization_engine) with an exact gradient (adjoint of
//! the rollout). The solver is warm-started from the previous solution shifted by one
//! step; because a point dead ahead gives no lateral gradient (a symmetric saddle), a few
//! constant yaw-rate sequences are solved as extra starts and the lowest cost wins.

use std::cell::RefCell;

use optimization_engine::{constraints::Rectangle, panoc::PANOCCache, panoc::PANOCOptimizer, Problem};
use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_positive, check_range},
    ConfigError, Planner, PlannerInput, Vec2,
};

use crate::{
    hit_memory::{HitMemory, HitMemoryConfig},
    unicycle::{UnicycleState, YawLag},
};

/// Configuration of [`Mpc`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpcConfig {
    /// Prediction horizon N in control periods (default 20, i.e. 2 s at dt = 0.1 s).
    /// Range `[1, 200]`.
    pub horizon_steps: usize,
    /// Move blocking: each decision variable is held for this many periods (default 2, so
    /// 10 decision variables). Range `[1, horizon_steps]`.
    pub block_steps: usize,
    /// Weight of the distance to the target along the horizon (1/(m s), default 1.0).
    pub w_distance: f64,
    /// Weight of the closest approach to the target over the horizon, a soft minimum of
    /// the distances with temperature `approach_softness_m` (1/m, default 3.0). Far from
    /// the target this is the terminal distance; near it, it rewards passing through the
    /// target rather than orbiting it (a constant-speed vehicle cannot stop).
    pub w_terminal: f64,
    /// Temperature of the closest-approach soft minimum (m, default 0.1). Range `(0, 10]`.
    pub approach_softness_m: f64,
    /// Weight of the heading error `1 - cos(psi - bearing)` along the horizon
    /// (1/s, default 0.5).
    pub w_heading: f64,
    /// Weight of the control effort `r^2` ((rad/s)^-2 s^-1, default 0.05).
    pub w_effort: f64,
    /// Weight of the change between consecutive decision variables (incl. the previous
    /// command) ((rad/s)^-2, default 1.0). It also gives the plan hysteresis: without it
    /// the planner flips between passing left and right of a point dead ahead.
    pub w_smooth: f64,
    /// Weight of the obstacle penalty `max(0, R - d)^2` (m^-2 s^-1, default 300).
    pub w_obstacle: f64,
    /// Penalty radius R around each range-derived point (m, default 0.3: body radius
    /// 0.07 + part of the unseen obstacle body behind the point + margin).
    pub obstacle_radius_m: f64,
    /// Smoothing length of the distance to the target (m, default 0.05).
    pub distance_smoothing_m: f64,
    /// Yaw-rate time constant of the internal model (s, default 0 = ideal unicycle, the
    /// paper's model). Range `[0, 2]`.
    pub yaw_time_constant_s: f64,
    /// Memory of range-derived points (default: 1.0 s). The points stay isolated
    /// observations (no shape is inferred between them); with the current readings only
    /// (`duration_s = 0`) the hit point slides along the obstacle with the beam as the
    /// vehicle turns, and the MPC cannot commit to a side (see `docs/planners.md`).
    pub memory: HitMemoryConfig,
    /// PANOC iteration cap per solve (default 60). Range `[1, 10000]`.
    pub max_iter: usize,
    /// PANOC tolerance on the fixed-point residual (default 1e-4). Range `[1e-12, 1]`.
    pub tolerance: f64,
    /// L-BFGS memory of PANOC (default 5). Range `[1, 50]`.
    pub lbfgs_memory: usize,
    /// Wall-clock cap per plan call, shared by all starts (ms, default 0 = off). A cap
    /// makes results depend on machine speed, so it is off for reproducible runs.
    pub max_time_ms: f64,
    /// Extra starts: constant yaw-rate sequences, as fractions of the bound (+1 = r_max,
    /// -1 = r_min), solved besides the shifted previous solution (default [-0.5, 0.5]).
    /// Each value in `[-1, 1]`, at most 8.
    pub extra_starts: Vec<f64>,
}

impl Default for MpcConfig {
    fn default() -> Self {
        Self {
            horizon_steps: 20,
            block_steps: 2,
            w_distance: 1.0,
            w_terminal: 3.0,
            approach_softness_m: 0.1,
            w_heading: 0.5,
            w_effort: 0.05,
            w_smooth: 1.0,
            w_obstacle: 300.0,
            obstacle_radius_m: 0.3,
            distance_smoothing_m: 0.05,
            yaw_time_constant_s: 0.0,
            memory: HitMemoryConfig { duration_s: 1.0, ..HitMemoryConfig::default() },
            max_iter: 60,
            tolerance: 1e-4,
            lbfgs_memory: 5,
            max_time_ms: 0.0,
            extra_starts: vec![-0.5, 0.5],
        }
    }
}

impl MpcConfig {
    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let usize_range = |field: &str, v: usize, lo: usize, hi: usize| {
            if v < lo || v > hi {
                Err(ConfigError::new(field, format!("{v} is outside the allowed range [{lo}, {hi}]")))
            } else {
                Ok(())
            }
        };
        usize_range("mpc.horizon_steps", self.horizon_steps, 1, 200)?;
        usize_range("mpc.block_steps", self.block_steps, 1, self.horizon_steps)?;
        for (f, v) in [
            ("mpc.w_distance", self.w_distance),
            ("mpc.w_terminal", self.w_terminal),
            ("mpc.w_heading", self.w_heading),
            ("mpc.w_effort", self.w_effort),
            ("mpc.w_smooth", self.w_smooth),
            ("mpc.w_obstacle", self.w_obstacle),
        ] {
            check_range(f, v, 0.0, 1e6)?;
        }
        check_positive("mpc.approach_softness_m", self.approach_softness_m)?;
        check_range("mpc.approach_softness_m", self.approach_softness_m, 0.0, 10.0)?;
        check_range("mpc.obstacle_radius_m", self.obstacle_radius_m, 0.0, 10.0)?;
        check_positive("mpc.distance_smoothing_m", self.distance_smoothing_m)?;
        check_range("mpc.distance_smoothing_m", self.distance_smoothing_m, 0.0, 1.0)?;
        check_range("mpc.yaw_time_constant_s", self.yaw_time_constant_s, 0.0, 2.0)?;
        self.memory.validate("mpc.memory")?;
        usize_range("mpc.max_iter", self.max_iter, 1, 10_000)?;
        check_range("mpc.tolerance", self.tolerance, 1e-12, 1.0)?;
        usize_range("mpc.lbfgs_memory", self.lbfgs_memory, 1, 50)?;
        check_range("mpc.max_time_ms", self.max_time_ms, 0.0, 10_000.0)?;
        if self.extra_starts.len() > 8 {
            return Err(ConfigError::new(
                "mpc.extra_starts",
                format!("{} starts given, at most 8 are allowed", self.extra_starts.len()),
            ));
        }
        for (i, &s) in self.extra_starts.iter().enumerate() {
            check_range(&format!("mpc.extra_starts[{i}]"), s, -1.0, 1.0)?;
        }
        Ok(())
    }

    /// Number of decision variables, `ceil(horizon_steps / block_steps)`.
    pub fn decision_len(&self) -> usize {
        self.horizon_steps.div_ceil(self.block_steps)
    }
}

/// Solver statistics of the last [`Mpc`] plan call.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MpcStats {
    /// Starts solved (shifted previous solution + extra starts).
    pub starts: usize,
    /// PANOC iterations summed over the starts.
    pub iterations: usize,
    /// Whether the winning start converged within the tolerance.
    pub converged: bool,
    /// Cost of the winning solution.
    pub cost: f64,
    /// Index of the winning start (0 = warm start).
    pub best_start: usize,
    /// Number of obstacle points in the problem.
    pub points: usize,
    /// Whether the solver failed on every start and the fallback heading controller was used.
    pub fallback: bool,
}

/// Per-step quantities of the forward rollout kept for the adjoint pass.
#[derive(Debug, Clone, Copy, Default)]
struct StepCache {
    /// Mid-step heading (rad).
    m: f64,
    /// State after the step.
    x: f64,
    y: f64,
    yaw: f64,
    /// Smoothed distance to the target after the step.
    d: f64,
}

/// The optimal control problem at one plan call (parameters only; no allocation).
struct Ocp<'a> {
    cfg: &'a MpcConfig,
    x0: UnicycleState,
    target: Vec2,
    v: f64,
    dt: f64,
    lag: YawLag,
    u_prev: f64,
    points: &'a [Vec2],
}

impl Ocp<'_> {
    /// Cost at `z`; with `grad` also its exact gradient (reverse pass over the rollout).
    fn eval(&self, z: &[f64], grad: Option<&mut [f64]>, steps: &mut [StepCache]) -> f64 {
        let (cost, d_min, sum_w) = self.forward(z, steps);
        if let Some(g) = grad {
            self.backward(z, g, steps, d_min, sum_w);
        }
        cost
    }

    /// Rolls the horizon out under `z`, filling `steps`; returns the cost, and the closest
    /// approach and soft-minimum weight sum the gradient needs.
    fn forward(&self, z: &[f64], steps: &mut [StepCache]) -> (f64, f64, f64) {
        let cfg = self.cfg;
        let n = cfg.horizon_steps;
        let b = cfg.block_steps;
        let dt = self.dt;
        let eps2 = cfg.distance_smoothing_m * cfg.distance_smoothing_m;
        let r_obs = cfg.obstacle_radius_m;
        let r_obs2 = r_obs * r_obs;
        let mut s = self.x0;
        let mut cost = 0.0;
        for (k, sc) in steps.iter_mut().enumerate().take(n) {
            let c = z[k / b];
            let dyaw = (dt - self.lag.k) * c + self.lag.k * s.r;
            sc.m = s.yaw + 0.5 * dyaw;
            s.step(c, self.v, dt, self.lag);
            sc.x = s.x;
            sc.y = s.y;
            sc.yaw = s.yaw;
            let ex = self.target.x - s.x;
            let ey = self.target.y - s.y;
            let ds = (ex * ex + ey * ey + eps2).sqrt();
            sc.d = ds;
            cost += dt * cfg.w_distance * ds;
            let (sy, cy) = s.yaw.sin_cos();
            cost += dt * cfg.w_heading * (1.0 - (cy * ex + sy * ey) / ds);
            let mut pen = 0.0;
            for o in self.points {
                let dx = s.x - o.x;
                let dy = s.y - o.y;
                let d2 = dx * dx + dy * dy;
                if d2 < r_obs2 {
                    let p = r_obs - d2.sqrt();
                    pen += p * p;
                }
            }
            cost += dt * cfg.w_obstacle * pen;
        }
        // Closest approach: soft minimum -tau log sum exp(-d_k / tau), shifted for stability.
        let tau = cfg.approach_softness_m;
        let d_min = steps[..n].iter().map(|s| s.d).fold(f64::INFINITY, f64::min);
        let sum_w: f64 = steps[..n].iter().map(|s| (-(s.d - d_min) / tau).exp()).sum();
        cost += cfg.w_terminal * (d_min - tau * sum_w.ln());
        let nz = z.len();
        for j in 0..nz {
            let len = (n - j * b).min(b) as f64;
            let prev = if j == 0 { self.u_prev } else { z[j - 1] };
            cost += dt * len * cfg.w_effort * z[j] * z[j] + cfg.w_smooth * (z[j] - prev) * (z[j] - prev);
        }
        (cost, d_min, sum_w)
    }

    /// The exact gradient of the cost at `z` into `g`, by a reverse pass over the rollout
    /// [`Ocp::forward`] left in `steps`.
    fn backward(&self, z: &[f64], g: &mut [f64], steps: &[StepCache], d_min: f64, sum_w: f64) {
        let cfg = self.cfg;
        let n = cfg.horizon_steps;
        let b = cfg.block_steps;
        let dt = self.dt;
        let r_obs = cfg.obstacle_radius_m;
        let r_obs2 = r_obs * r_obs;
        let tau = cfg.approach_softness_m;
        let nz = z.len();

        g.iter_mut().for_each(|v| *v = 0.0);
        let (mut lx, mut ly, mut lpsi, mut lra) = (0.0, 0.0, 0.0, 0.0);
        let (a, kk) = (self.lag.a, self.lag.k);
        for k in (0..n).rev() {
            let sc = steps[k];
            // Stage-cost gradient at the state after step k.
            let ex = self.target.x - sc.x;
            let ey = self.target.y - sc.y;
            let ds = sc.d;
            let w_d = dt * cfg.w_distance + cfg.w_terminal * (-(ds - d_min) / tau).exp() / sum_w;
            // d ds / d p = -e / ds.
            let mut gx = -w_d * ex / ds;
            let mut gy = -w_d * ey / ds;
            let (sy, cy) = sc.yaw.sin_cos();
            let he = cy * ex + sy * ey;
            let wh = dt * cfg.w_heading;
            // f = 1 - h.e/ds; df/dp = h/ds - (h.e) e / ds^3; df/dyaw = -(hperp.e)/ds.
            let ds3 = ds * ds * ds;
            gx += wh * (cy / ds - he * ex / ds3);
            gy += wh * (sy / ds - he * ey / ds3);
            let gyaw = -wh * (-sy * ex + cy * ey) / ds;
            for o in self.points {
                let dx = sc.x - o.x;
                let dy = sc.y - o.y;
                let d2 = dx * dx + dy * dy;
                if d2 < r_obs2 && d2 > 1e-24 {
                    let d = d2.sqrt();
                    let f = -2.0 * dt * cfg.w_obstacle * (r_obs - d) / d;
                    gx += f * dx;
                    gy += f * dy;
                }
            }
            lx += gx;
            ly += gy;
            lpsi += gyaw;
            // Reverse of step k.
            let (sm, cm) = sc.m.sin_cos();
            let lm = self.v * dt * (-sm * lx + cm * ly);
            let ldyaw = lpsi + 0.5 * lm;
            g[k / b] += (1.0 - a) * lra + (dt - kk) * ldyaw;
            lpsi += lm;
            lra = a * lra + kk * ldyaw;
        }
        for j in 0..nz {
            let len = (n - j * b).min(b) as f64;
            let prev = if j == 0 { self.u_prev } else { z[j - 1] };
            g[j] += 2.0 * dt * len * cfg.w_effort * z[j] + 2.0 * cfg.w_smooth * (z[j] - prev);
            if j + 1 < nz {
                g[j] -= 2.0 * cfg.w_smooth * (z[j + 1] - z[j]);
            }
        }
    }
}

/// Receding-horizon MPC on range-derived points, solved by PANOC.
///
/// Allocates its solver cache and buffers once in [`Mpc::new`]; a plan call allocates
/// nothing (unless more hit points arrive than the buffers were sized for).
pub struct Mpc {
    cfg: MpcConfig,
    memory: HitMemory,
    cache: PANOCCache<f64>,
    points: Vec<Vec2>,
    steps: RefCell<Vec<StepCache>>,
    z: Vec<f64>,
    best: Vec<f64>,
    prev: Vec<f64>,
    shifted: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    has_prev: bool,
    u_prev: f64,
    r_est: f64,
    stats: MpcStats,
}

impl std::fmt::Debug for Mpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mpc").field("cfg", &self.cfg).field("stats", &self.stats).finish_non_exhaustive()
    }
}

impl Mpc {
    /// Validates `cfg` and allocates the solver cache.
    pub fn new(cfg: MpcConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let nz = cfg.decision_len();
        let memory = HitMemory::new(cfg.memory).map_err(|e| e.within("mpc"))?;
        let cache = PANOCCache::new(nz, cfg.tolerance, cfg.lbfgs_memory);
        Ok(Self {
            memory,
            cache,
            points: Vec::with_capacity(cfg.memory.max_points + 8),
            steps: RefCell::new(vec![StepCache::default(); cfg.horizon_steps]),
            z: vec![0.0; nz],
            best: vec![0.0; nz],
            prev: vec![0.0; nz],
            shifted: vec![0.0; nz],
            lo: vec![0.0; nz],
            hi: vec![0.0; nz],
            has_prev: false,
            u_prev: 0.0,
            r_est: 0.0,
            stats: MpcStats::default(),
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MpcConfig {
        &self.cfg
    }

    /// Solver statistics of the last plan call.
    pub fn last_stats(&self) -> MpcStats {
        self.stats
    }

    /// The optimised yaw-rate sequence of the last plan call, one value per block (rad/s).
    pub fn last_solution(&self) -> &[f64] {
        &self.prev
    }

    /// The previous solution shifted by one period and re-blocked into `self.shifted`.
    fn shift_previous(&mut self) {
        let n = self.cfg.horizon_steps;
        let b = self.cfg.block_steps;
        for (j, out) in self.shifted.iter_mut().enumerate() {
            let (start, end) = (j * b, ((j + 1) * b).min(n));
            let mut acc = 0.0;
            for k in start..end {
                acc += self.prev[((k + 1).min(n - 1)) / b];
            }
            *out = acc / (end - start) as f64;
        }
    }
}

impl Planner for Mpc {
    fn name(&self) -> String {
        "mpc".into()
    }

    fn reset(&mut self) {
        self.memory.clear();
        self.has_prev = false;
        self.u_prev = 0.0;
        self.r_est = 0.0;
        self.prev.iter_mut().for_each(|v| *v = 0.0);
        self.stats = MpcStats::default();
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        self.prepare(input);
        let (r_min, r_max) = (input.r_min, input.r_max);

        let ocp = Ocp {
            cfg: &self.cfg,
            x0: UnicycleState { x: input.pose.x, y: input.pose.y, yaw: input.pose.yaw, r: self.r_est },
            target: input.target,
            v: input.speed,
            dt: input.dt,
            lag: YawLag::new(self.cfg.yaw_time_constant_s, input.dt),
            u_prev: self.u_prev,
            points: &self.points,
        };
        let steps = &self.steps;
        let bounds = Rectangle::new(Some(&self.lo), Some(&self.hi));
        let df = |u: &[f64], g: &mut [f64]| -> Result<(), optimization_engine::SolverError> {
            ocp.eval(u, Some(g), &mut steps.borrow_mut());
            Ok(())
        };
        let f = |u: &[f64], c: &mut f64| -> Result<(), optimization_engine::SolverError> {
            *c = ocp.eval(u, None, &mut steps.borrow_mut());
            Ok(())
        };
        let n_starts = 1 + self.cfg.extra_starts.len();
        let per_start = (self.cfg.max_time_ms > 0.0)
            .then(|| std::time::Duration::from_secs_f64(self.cfg.max_time_ms * 1e-3 / n_starts as f64));
        let mut stats = MpcStats {
            starts: n_starts,
            cost: f64::INFINITY,
            points: self.points.len(),
            ..Default::default()
        };
        for start in 0..n_starts {
            if start == 0 {
                self.z.copy_from_slice(&self.shifted);
            } else {
                let frac = self.cfg.extra_starts[start - 1];
                let r = if frac >= 0.0 { frac * r_max } else { -frac * r_min };
                self.z.iter_mut().for_each(|v| *v = r);
            }
            for v in self.z.iter_mut() {
                *v = v.clamp(r_min, r_max);
            }
            let problem = Problem::new(&bounds, df, f);
            let mut opt = PANOCOptimizer::new(problem, &mut self.cache).with_max_iter(self.cfg.max_iter);
            if let Some(d) = per_start {
                opt = opt.with_max_duration(d);
            }
            let Ok(status) = opt.solve(&mut self.z) else { continue };
            stats.iterations += status.iterations();
            let cost = status.cost_value();
            if cost.is_finite() && cost < stats.cost {
                stats.cost = cost;
                stats.best_start = start;
                stats.converged = status.has_converged();
                self.best.copy_from_slice(&self.z);
            }
        }
        self.commit(stats, input)
    }
}

impl Mpc {
    /// The obstacle points of this call (the hit memory updated with the new readings),
    /// the command bounds, and the warm start shifted from the previous solution.
    fn prepare(&mut self, input: &PlannerInput<'_>) {
        self.memory.update(input);
        self.points.clear();
        self.points.extend(self.memory.points().iter().map(|h| h.p));
        let (r_min, r_max) = (input.r_min, input.r_max);
        self.lo.iter_mut().for_each(|v| *v = r_min);
        self.hi.iter_mut().for_each(|v| *v = r_max);
        if self.has_prev {
            self.shift_previous();
        } else {
            self.shifted.iter_mut().for_each(|v| *v = 0.0);
        }
    }

    /// The best start's first command, its sequence kept for the next warm start (when
    /// every start failed, a turn toward the target), and the yaw-rate estimate advanced.
    fn commit(&mut self, mut stats: MpcStats, input: &PlannerInput<'_>) -> f64 {
        let (r_min, r_max) = (input.r_min, input.r_max);
        let cmd = if stats.cost.is_finite() {
            self.prev.copy_from_slice(&self.best);
            self.has_prev = true;
            self.best[0]
        } else {
            // Every start failed (non-finite cost): steer toward the target.
            stats.fallback = true;
            self.has_prev = false;
            (2.0 * input.pose.bearing_to(input.target)).clamp(r_min, r_max)
        };
        let cmd = cmd.clamp(r_min, r_max);
        let lag = YawLag::new(self.cfg.yaw_time_constant_s, input.dt);
        self.r_est = lag.rate_after(self.r_est, cmd);
        self.u_prev = cmd;
        self.stats = stats;
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        for tau in [0.0, 0.15] {
            let cfg = MpcConfig {
                yaw_time_constant_s: tau,
                block_steps: 3,
                horizon_steps: 17,
                ..Default::default()
            };
            let points = [Vec2::new(0.6, 0.05), Vec2::new(0.9, -0.2), Vec2::new(0.3, 0.3)];
            let ocp = Ocp {
                cfg: &cfg,
                x0: UnicycleState { x: 0.0, y: 0.0, yaw: 0.1, r: 0.3 },
                target: Vec2::new(2.0, 0.5),
                v: 0.5,
                dt: 0.1,
                lag: YawLag::new(tau, 0.1),
                u_prev: 0.2,
                points: &points,
            };
            let nz = cfg.decision_len();
            let mut steps = vec![StepCache::default(); cfg.horizon_steps];
            let z: Vec<f64> = (0..nz).map(|j| 0.7 * ((j as f64) * 1.3).sin()).collect();
            let mut g = vec![0.0; nz];
            ocp.eval(&z, Some(&mut g), &mut steps);
            for j in 0..nz {
                let h = 1e-6;
                let mut zp = z.clone();
                zp[j] += h;
                let mut zm = z.clone();
                zm[j] -= h;
                let fd = (ocp.eval(&zp, None, &mut steps) - ocp.eval(&zm, None, &mut steps)) / (2.0 * h);
                assert!((fd - g[j]).abs() < 1e-5 * (1.0 + fd.abs()), "tau {tau} j {j}: fd {fd} vs {}", g[j]);
            }
        }
    }

    #[test]
    fn invalid_config_names_the_field() {
        let e = Mpc::new(MpcConfig { block_steps: 30, ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "mpc.block_steps");
        let e = Mpc::new(MpcConfig { extra_starts: vec![2.0], ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "mpc.extra_starts[0]");
        let e = Mpc::new(MpcConfig { w_obstacle: f64::NAN, ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "mpc.w_obstacle");
    }
}
