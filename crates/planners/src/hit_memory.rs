//! Range-derived obstacle points: the only obstacle information the sparse planners get.
//!
//! Every reading `Some(d)` of a beam becomes one world-frame point, the beam's mount point
//! plus `d` along the beam, rotated and translated by the (estimated) pose. The points are
//! *isolated observations* (the paper's description of its MPC baseline): no shape is
//! inferred between them. Optionally the points are remembered for a short time, still
//! as isolated points.

use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_range, ConfigError},
    Beam, PlannerInput, Pose2, RangeReading, Vec2,
};

/// Configuration of [`HitMemory`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HitMemoryConfig {
    /// How long a hit point is kept after it was observed (s, default 0 = only the current
    /// readings are used, as in the paper's MPC baseline). Range `[0, 60]`.
    pub duration_s: f64,
    /// Upper bound on the points kept; the oldest go first (default 64). Range `[1, 4096]`.
    pub max_points: usize,
    /// A new point closer than this to a remembered one replaces it (m, default 0.05).
    /// Range `[0, 1]`.
    pub merge_distance_m: f64,
}

impl Default for HitMemoryConfig {
    fn default() -> Self {
        Self { duration_s: 0.0, max_points: 64, merge_distance_m: 0.05 }
    }
}

impl HitMemoryConfig {
    /// Checks every field; `prefix` is the dotted path used in errors (e.g. `mpc.memory`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        check_range(&format!("{prefix}.duration_s"), self.duration_s, 0.0, 60.0)?;
        if self.max_points == 0 || self.max_points > 4096 {
            return Err(ConfigError::new(
                format!("{prefix}.max_points"),
                format!("{} is outside the allowed range [1, 4096]", self.max_points),
            ));
        }
        check_range(&format!("{prefix}.merge_distance_m"), self.merge_distance_m, 0.0, 1.0)?;
        Ok(())
    }
}

/// One remembered hit point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HitPoint {
    /// World position (m).
    pub p: Vec2,
    /// Episode time at which it was observed (s).
    pub t: f64,
    /// Which beam returned it (index into the beams).
    pub beam: usize,
}

/// World-frame hit points from the current and (optionally) recent range readings.
#[derive(Debug, Clone)]
pub struct HitMemory {
    cfg: HitMemoryConfig,
    points: Vec<HitPoint>,
    last_t: f64,
}

impl HitMemory {
    /// Builds an empty memory after validating `cfg`.
    pub fn new(cfg: HitMemoryConfig) -> Result<Self, ConfigError> {
        cfg.validate("memory")?;
        Ok(Self { cfg, points: Vec::with_capacity(cfg.max_points + 8), last_t: f64::NEG_INFINITY })
    }

    /// Forgets every point.
    pub fn clear(&mut self) {
        self.points.clear();
        self.last_t = f64::NEG_INFINITY;
    }

    /// Adds the hit points of `input.ranges` and drops expired ones.
    ///
    /// A time that goes backwards (a new episode without [`HitMemory::clear`]) clears the
    /// memory first.
    pub fn update(&mut self, input: &PlannerInput<'_>) {
        self.add(input.t, input.pose, input.beams, input.ranges);
    }

    /// [`HitMemory::update`] from its parts: the readings `ranges` of `beams` (body frame)
    /// taken at time `t` (s) from `pose`.
    pub fn add(&mut self, t: f64, pose: Pose2, beams: &[Beam], ranges: &[RangeReading]) {
        if t < self.last_t {
            self.points.clear();
        }
        self.last_t = t;
        // Keep points observed within duration_s before now; with duration 0 this keeps
        // nothing older than the current step. The tolerance absorbs float error in t.
        let horizon = self.cfg.duration_s + 1e-9;
        self.points.retain(|h| t - h.t <= horizon && h.t < t);
        for (k, (beam, reading)) in beams.iter().zip(ranges).enumerate() {
            let Some(d) = *reading else { continue };
            if !d.is_finite() {
                continue;
            }
            let p = pose.body_to_world(beam.body_point(d));
            let merge2 = self.cfg.merge_distance_m * self.cfg.merge_distance_m;
            self.points.retain(|h| h.t == t || (h.p - p).norm2() > merge2);
            self.points.push(HitPoint { p, t, beam: k });
        }
        if self.points.len() > self.cfg.max_points {
            // Points are appended in time order, so the oldest are at the front.
            let extra = self.points.len() - self.cfg.max_points;
            self.points.drain(..extra);
        }
    }

    /// The points currently held (current readings last).
    pub fn points(&self) -> &[HitPoint] {
        &self.points
    }

    /// The configuration.
    pub fn config(&self) -> &HitMemoryConfig {
        &self.cfg
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::input;
    use trinav_core::{Beam, Pose2};

    #[test]
    fn points_are_in_world_frame_and_expire() {
        let beams = Beam::default_three();
        let mut m = HitMemory::new(HitMemoryConfig { duration_s: 0.25, ..Default::default() }).unwrap();
        let pose = Pose2::new(1.0, 1.0, std::f64::consts::FRAC_PI_2);
        m.update(&input(0.0, pose, &[Some(1.0), None, Some(0.5)], &beams));
        let pts: Vec<Vec2> = m.points().iter().map(|h| h.p).collect();
        assert_eq!(pts.len(), 2);
        // Facing +y: front hit at (1, 2); right beam points to +x: (1.5, 1).
        assert!((pts[0].x - 1.0).abs() < 1e-12 && (pts[0].y - 2.0).abs() < 1e-12);
        assert!((pts[1].x - 1.5).abs() < 1e-12 && (pts[1].y - 1.0).abs() < 1e-12);
        m.update(&input(0.2, pose, &[None, None, None], &beams));
        assert_eq!(m.points().len(), 2);
        m.update(&input(0.3, pose, &[None, None, None], &beams));
        assert_eq!(m.points().len(), 0);
    }

    #[test]
    fn zero_duration_keeps_only_current_readings() {
        let beams = Beam::default_three();
        let mut m = HitMemory::new(HitMemoryConfig::default()).unwrap();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        m.update(&input(0.0, pose, &[Some(1.0), None, None], &beams));
        assert_eq!(m.points().len(), 1);
        m.update(&input(0.1, pose, &[None, Some(2.0), None], &beams));
        assert_eq!(m.points().len(), 1);
        assert!((m.points()[0].p.y - 2.0).abs() < 1e-12);
    }

    #[test]
    fn nearby_points_merge_and_capacity_is_bounded() {
        let beams = Beam::default_three();
        let cfg = HitMemoryConfig { duration_s: 10.0, max_points: 3, merge_distance_m: 0.05 };
        let mut m = HitMemory::new(cfg).unwrap();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        m.update(&input(0.0, pose, &[Some(1.0), None, None], &beams));
        m.update(&input(0.1, pose, &[Some(1.01), None, None], &beams));
        assert_eq!(m.points().len(), 1);
        for k in 0..5 {
            m.update(&input(0.2 + 0.1 * k as f64, pose, &[Some(1.5 + 0.2 * k as f64), None, None], &beams));
        }
        assert_eq!(m.points().len(), 3);
        assert!(m.points()[2].p.x > 2.2);
    }

    #[test]
    fn invalid_config_names_the_field() {
        let e = HitMemory::new(HitMemoryConfig { duration_s: -1.0, ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "memory.duration_s");
    }
}
