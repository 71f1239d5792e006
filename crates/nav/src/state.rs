//! The policy's state vector (SPEC section 8).
//!
//! With the map (68 inputs at the defaults): `g` (m*m grid features, row-major) followed by
//! `l(t), Psi(t), l(t-1), Psi(t-1)`. Without the map (10 inputs with three beams):
//! `l(t), Psi(t), l(t-1), Psi(t-1)`, then the ranges at t, then the ranges at t-1, each
//! divided by the max range, "no return" = 1. Beyond the paper, `map_with_ranges` appends
//! the ranges at t and t-1 to the with-map state (74 inputs).

use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_positive_at_most, check_range},
    ConfigError, Pose2, RangeReading, Vec2,
};

/// How the target distance is scaled to l in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", tag = "kind", deny_unknown_fields)]
pub enum DistanceScale {
    /// Divide by the workspace diagonal (SPEC default).
    #[default]
    WorkspaceDiagonal,
    /// Divide by a fixed length (m).
    Fixed {
        /// The length (m, > 0).
        metres: f64,
    },
    /// Divide by the distance at the start of the episode (scale-free across world sizes).
    InitialDistance,
}

impl DistanceScale {
    /// Validates the fixed length.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let DistanceScale::Fixed { metres } = self {
            check_range("state.distance_scale.metres", *metres, 1e-3, 1e4)?;
        }
        Ok(())
    }

    /// The divisor (m) for an episode in a workspace with diagonal `diag` (m) whose
    /// initial target distance is `d0` (m).
    pub fn divisor(&self, diag: f64, d0: f64) -> f64 {
        match *self {
            DistanceScale::WorkspaceDiagonal => diag,
            DistanceScale::Fixed { metres } => metres,
            DistanceScale::InitialDistance => d0.max(1e-6),
        }
    }
}

/// Scaled distance l in [0, 1] and scaled bearing error Psi = |e| / pi in [0, 1].
pub fn target_terms(pose: Pose2, target: Vec2, divisor: f64) -> (f64, f64) {
    let (l, e) = target_terms_signed(pose, target, divisor);
    (l, e.abs())
}

/// (l, e / pi): like [`target_terms`] with the bearing error's sign kept (positive: the
/// target is to the left), in [-1, 1].
pub fn target_terms_signed(pose: Pose2, target: Vec2, divisor: f64) -> (f64, f64) {
    let d = (target - pose.position()).norm();
    let l = (d / divisor).clamp(0.0, 1.0);
    let e = pose.bearing_to(target) / std::f64::consts::PI;
    (l, e)
}

/// Remembered ranges: the policy's state also holds, for each of `sectors` equal sectors
/// around the vehicle, the distance to the nearest range return of the last
/// `duration_s`, as a virtual ring of beams built from memory (beyond the paper). Sector
/// k is centred on bearing k * 2 pi / sectors (body frame, counter-clockwise from ahead);
/// each value is distance / `reach_m`, 1 when no remembered return lies within reach.
/// The grid map keeps the same returns, but it fades (rho per step) and pools them into
/// 0.5 m cells; these keep every return for as long, and as exactly, as the shield does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MemoryRanges {
    /// Number of sectors (range [4, [`MAX_SECTORS`]], default 16).
    pub sectors: usize,
    /// How long a return is remembered (s, range (0, 60], default 20).
    pub duration_s: f64,
    /// Distances are divided by this and capped at 1 (m, range (0, 20], default 2).
    pub reach_m: f64,
    /// A return closer than this to a remembered one replaces it (m, range [0, 1],
    /// default 0.05).
    pub merge_distance_m: f64,
    /// Upper bound on the returns remembered, the oldest go first (range [1, 4096],
    /// default 1024).
    pub max_points: usize,
    /// Each return is joined to the same beam's previous remembered return by a segment
    /// when the two lie within this distance (m, range [0, 1], default 0: returns stay
    /// isolated points). A beam sweeping along a wall leaves a chain of close returns, so
    /// joined they read as the surface they came from rather than as points with gaps.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub join_m: f64,
    /// Above 0, a second input per sector: the age of the return its distance is to,
    /// divided by this and capped at 1 (1 also where the sector holds none) (s, range
    /// [0, 60], default 0: no ages). A post seen again stays young (a return merges into
    /// a newer one), the trail a mover leaves grows older toward where it came from.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub age_s: f64,
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

/// Most sectors [`MemoryRanges`] allows.
pub const MAX_SECTORS: usize = 64;

impl Default for MemoryRanges {
    fn default() -> Self {
        Self {
            sectors: 16,
            duration_s: 20.0,
            reach_m: 2.0,
            merge_distance_m: 0.05,
            max_points: 1024,
            join_m: 0.0,
            age_s: 0.0,
        }
    }
}

impl MemoryRanges {
    /// Validates every field; errors name `memory_ranges.*`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(4..=MAX_SECTORS).contains(&self.sectors) {
            return Err(ConfigError::new(
                "memory_ranges.sectors",
                format!("{} is outside the allowed range [4, {MAX_SECTORS}]", self.sectors),
            ));
        }
        check_positive_at_most("memory_ranges.duration_s", self.duration_s, 60.0)?;
        check_positive_at_most("memory_ranges.reach_m", self.reach_m, 20.0)?;
        check_range("memory_ranges.join_m", self.join_m, 0.0, 1.0)?;
        check_range("memory_ranges.age_s", self.age_s, 0.0, 60.0)?;
        self.hit_memory().validate("memory_ranges")
    }

    /// How many inputs the memory adds to the state: one per sector, two with ages.
    pub fn inputs(&self) -> usize {
        if self.age_s > 0.0 {
            2 * self.sectors
        } else {
            self.sectors
        }
    }

    /// The memory that holds the returns.
    pub fn hit_memory(&self) -> trinav_planners::HitMemoryConfig {
        trinav_planners::HitMemoryConfig {
            duration_s: self.duration_s,
            max_points: self.max_points,
            merge_distance_m: self.merge_distance_m,
        }
    }
}

/// Writes the remembered ranges of `points` (world frame) seen from `pose` into `out`
/// (one value per sector, see [`MemoryRanges`]); with `join_m > 0` the segments between
/// successive returns of one beam that lie within `join_m` of each other count too
/// (sampled every [`JOIN_STEP_M`]). With `ages = Some((t, age_s))`, `out` holds twice as
/// many values: the distances, then per sector the age at time `t` (s) of the return the
/// distance is to, divided by `age_s` and capped at 1 (a joined segment's samples take the
/// age of its newer end).
pub fn write_memory_ranges(
    out: &mut [f32],
    points: &[trinav_planners::HitPoint],
    pose: Pose2,
    reach_m: f64,
    join_m: f64,
    ages: Option<(f64, f64)>,
) {
    let k = if ages.is_some() { out.len() / 2 } else { out.len() };
    let width = std::f64::consts::TAU / k as f64;
    // `out` has one slot per sector, at most MAX_SECTORS (validated with the config).
    let mut best = [(reach_m, f64::NEG_INFINITY); MAX_SECTORS];
    let reach2 = reach_m * reach_m;
    let (sin, cos) = pose.yaw.sin_cos();
    let mut visit = |px: f64, py: f64, t: f64| {
        let (dx, dy) = (px - pose.x, py - pose.y);
        let d2 = dx * dx + dy * dy;
        if d2 >= reach2 {
            return;
        }
        // Body frame, as Pose2::world_to_body, with the yaw's sine and cosine taken once.
        let (bx, by) = (cos * dx + sin * dy, -sin * dx + cos * dy);
        let s = ((by.atan2(bx) / width).round() as i64).rem_euclid(k as i64) as usize;
        let d = d2.sqrt();
        if d < best[s].0 {
            best[s] = (d, t);
        }
    };
    // The same beam's previous return, by beam (points are in time order).
    let beams = if join_m > 0.0 { points.iter().map(|h| h.beam + 1).max().unwrap_or(0) } else { 0 };
    let mut last: Vec<Option<trinav_core::Vec2>> = vec![None; beams];
    for h in points {
        visit(h.p.x, h.p.y, h.t);
        if join_m > 0.0 {
            if let Some(q) = last[h.beam] {
                let len = (h.p - q).norm();
                if len <= join_m && len > JOIN_STEP_M {
                    let n = (len / JOIN_STEP_M).ceil() as usize;
                    for i in 1..n {
                        let f = i as f64 / n as f64;
                        visit(q.x + f * (h.p.x - q.x), q.y + f * (h.p.y - q.y), h.t);
                    }
                }
            }
            last[h.beam] = Some(h.p);
        }
    }
    let (dist, age) = out.split_at_mut(k);
    for (o, b) in dist.iter_mut().zip(&best) {
        *o = (b.0 / reach_m) as f32;
    }
    if let Some((now, age_s)) = ages {
        for (o, b) in age.iter_mut().zip(&best) {
            *o = if b.1.is_finite() { ((now - b.1).max(0.0) / age_s).min(1.0) as f32 } else { 1.0 };
        }
    }
}

/// Spacing of the samples along a joined segment (m).
pub const JOIN_STEP_M: f64 = 0.05;

/// Normalised range: reading / max range, "no return" = 1.
pub fn normalised_range(r: RangeReading, max_range: f64) -> f32 {
    match r {
        Some(d) => (d / max_range).clamp(0.0, 1.0) as f32,
        None => 1.0,
    }
}

/// Number of inputs: `features + 4` with the map, `4 + 2 * beams` without.
pub fn obs_len(use_map: bool, features: usize, beams: usize) -> usize {
    if use_map {
        features + 4
    } else {
        4 + 2 * beams
    }
}

/// Writes the with-map state into `out` (length `g.len() + 4`).
pub fn write_map_state(out: &mut [f32], g: &[f32], l: f64, psi: f64, l_prev: f64, psi_prev: f64) {
    let m = g.len();
    out[..m].copy_from_slice(g);
    out[m] = l as f32;
    out[m + 1] = psi as f32;
    out[m + 2] = l_prev as f32;
    out[m + 3] = psi_prev as f32;
}

/// Writes the no-map state into `out` (length `4 + 2 * ranges.len()`).
#[allow(clippy::too_many_arguments)]
pub fn write_nomap_state(
    out: &mut [f32],
    l: f64,
    psi: f64,
    l_prev: f64,
    psi_prev: f64,
    ranges: &[RangeReading],
    ranges_prev: &[RangeReading],
    max_range: f64,
) {
    out[0] = l as f32;
    out[1] = psi as f32;
    out[2] = l_prev as f32;
    out[3] = psi_prev as f32;
    write_ranges(&mut out[4..], ranges, ranges_prev, max_range);
}

/// Writes the normalised ranges at t, then at t-1, into `out` (length `2 * ranges.len()`):
/// the tail of the no-map state, and of the with-map state with `map_with_ranges`.
pub fn write_ranges(out: &mut [f32], ranges: &[RangeReading], ranges_prev: &[RangeReading], max_range: f64) {
    let k = ranges.len();
    for (i, r) in ranges.iter().enumerate() {
        out[i] = normalised_range(*r, max_range);
    }
    for (i, r) in ranges_prev.iter().enumerate() {
        out[k + i] = normalised_range(*r, max_range);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_with_map() {
        let g: Vec<f32> = (0..64).map(|i| i as f32).collect();
        let mut out = vec![0.0; obs_len(true, 64, 3)];
        assert_eq!(out.len(), 68);
        write_map_state(&mut out, &g, 0.5, 0.25, 0.6, 0.3);
        assert_eq!(&out[..64], &g[..]);
        assert_eq!(&out[64..], &[0.5, 0.25, 0.6, 0.3]);
    }

    #[test]
    fn layout_without_map() {
        let mut out = vec![0.0; obs_len(false, 64, 3)];
        assert_eq!(out.len(), 10);
        write_nomap_state(
            &mut out,
            0.1,
            0.2,
            0.3,
            0.4,
            &[Some(2.0), None, Some(4.0)],
            &[Some(1.0), Some(0.0), None],
            4.0,
        );
        assert_eq!(out, vec![0.1, 0.2, 0.3, 0.4, 0.5, 1.0, 1.0, 0.25, 0.0, 1.0]);
    }

    #[test]
    fn target_terms_scaled() {
        let p = Pose2::new(0.0, 0.0, 0.0);
        let (l, psi) = target_terms(p, Vec2::new(0.0, 3.0), 6.0);
        assert!((l - 0.5).abs() < 1e-12 && (psi - 0.5).abs() < 1e-12);
        let (l, psi) = target_terms(p, Vec2::new(-10.0, 0.0), 6.0);
        assert_eq!(l, 1.0);
        assert!((psi - 1.0).abs() < 1e-12);
        assert_eq!(DistanceScale::InitialDistance.divisor(7.0, 2.5), 2.5);
        assert_eq!(DistanceScale::default().divisor(7.0, 2.5), 7.0);
    }
}
