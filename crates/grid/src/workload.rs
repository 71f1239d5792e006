//! A deterministic synthetic workload for benchmarks: a turning flight at the paper's
//! 0.5 m/s (0.05 m per 0.1 s step) with three beams that hit inside the grid on most steps
//! and a target inside the grid, so every step does the full work (update of a grid that
//! is full of marks, decay, three beam marks, target mark, extraction).
//!
//! Positions come from integrating the unicycle at constant speed, not from a closed-form
//! spiral such as `0.05 t (cos 0.05 t, sin 0.05 t)`, whose speed grows with t: there the
//! grid is almost always empty after the move and a benchmark under-reports the cost of
//! a step by about 6x.

use crate::types::BeamSample;

/// Control period of the workload (s).
pub const DT: f64 = 0.1;
/// Forward speed of the workload (m/s), the paper's u.
pub const SPEED: f64 = 0.5;

/// One step's inputs: world pose (x, y, yaw), the three beams, the world target.
pub type Inputs = ((f64, f64, f64), [BeamSample; 3], (f64, f64));

/// The benchmark flight. Yaw rate `0.2 + 0.8 sin(0.3 t dt)` rad/s (inside the paper's
/// [-1, 1]), so the vehicle circles (mean radius 2.5 m) and the grid rotates every step.
#[derive(Debug, Clone)]
pub struct BenchWorkload {
    t: usize,
    coverage_m: f64,
    x: f64,
    y: f64,
    yaw: f64,
}

impl BenchWorkload {
    /// A flight starting at the origin, heading +x, for a grid of side `coverage_m`.
    pub fn new(coverage_m: f64) -> Self {
        BenchWorkload { t: 0, coverage_m, x: 0.0, y: 0.0, yaw: 0.0 }
    }

    /// The current pose (where the grid should be reset).
    pub fn pose(&self) -> (f64, f64, f64) {
        (self.x, self.y, self.yaw)
    }

    /// Advances one control step and returns that step's inputs.
    pub fn next_inputs(&mut self) -> Inputs {
        let tf = self.t as f64;
        let r = 0.2 + 0.8 * libm::sin(0.3 * tf * DT);
        self.yaw += r * DT;
        self.x += SPEED * DT * libm::cos(self.yaw);
        self.y += SPEED * DT * libm::sin(self.yaw);
        self.t += 1;
        let tf = self.t as f64;
        let half = 0.5 * self.coverage_m;
        // Hits between 0.3 and 0.9 of the grid's half-side: always inside the grid.
        let range = |k: f64| Some(half * (0.3 + 0.6 * (0.5 + 0.5 * libm::sin(0.7 * tf + k))));
        let beams = [
            BeamSample { angle: 0.0, mount_x: 0.03, mount_y: 0.0, range: range(0.0) },
            BeamSample {
                angle: core::f64::consts::FRAC_PI_2,
                mount_x: 0.0,
                mount_y: 0.03,
                range: range(2.0),
            },
            BeamSample {
                angle: -core::f64::consts::FRAC_PI_2,
                mount_x: 0.0,
                mount_y: -0.03,
                range: range(4.0),
            },
        ];
        let yaw = self.yaw;
        let target = (self.x + 0.6 * half * libm::cos(yaw + 0.5), self.y + 0.6 * half * libm::sin(yaw + 0.5));
        ((self.x, self.y, yaw), beams, target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flies_at_constant_speed_and_stays_bounded() {
        let mut w = BenchWorkload::new(2.0);
        let mut prev = w.pose();
        for _ in 0..5000 {
            let ((x, y, yaw), beams, _) = w.next_inputs();
            let step = ((x - prev.0).powi(2) + (y - prev.1).powi(2)).sqrt();
            assert!((step - SPEED * DT).abs() < 1e-12, "step length {step}");
            assert!((yaw - prev.2).abs() <= 0.1 + 1e-12);
            assert!(x.abs() < 20.0 && y.abs() < 20.0, "flight left the 20 m box: ({x}, {y})");
            assert!(beams.iter().all(|b| b.range.is_some_and(|r| r > 0.0 && r < 1.0)));
            prev = (x, y, yaw);
        }
    }
}
