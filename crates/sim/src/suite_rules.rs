//! The placement rules of the `paper` and `dense` suites ([`SuiteRules`]): what the
//! generator of [`crate::suite`] places where, the values fitted to the paper, and their
//! validation.

use crate::obstacle::{DEFAULT_CYLINDER_RADIUS, DEFAULT_OBSTACLE_SPEED};
use crate::scenario::DEFAULT_CAPTURE_RADIUS;
use crate::suite::{Level, SuiteSize};
use serde::{Deserialize, Serialize};
use trinav_core::error::{check_positive, check_positive_at_most, check_range, ConfigError};

/// Placement rules of the generator (all distances are surface distances, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteRules {
    /// Side of the square workspace centred at the origin (m).
    pub side_m: f64,
    /// Targets' square half-side as a fraction of the workspace half-side.
    pub target_ring: f64,
    /// Share of the targets' square perimeter the targets are spread over, in (0, 1]:
    /// 1 is the whole ring (starting at (a, 0), counter-clockwise); below 1 an arc centred
    /// on the start heading (+x).
    pub target_arc: f64,
    /// Order the targets so that any first N of them are spread over the arc (bit-reversed
    /// index order) rather than adjacent; `eval --targets N` flies the first N.
    pub interleave_targets: bool,
    /// Targets per layout.
    pub targets: usize,
    /// Obstacle radius (m).
    pub radius: f64,
    /// Half-side of the square obstacle field as a fraction of the largest one that keeps
    /// `target_clearance_m` from the ring: at most 1 the field lies inside the ring, above
    /// 1 it reaches past it toward the walls (at most so far that the obstacles stay
    /// inside the workspace).
    pub field_frac: f64,
    /// `field_frac` of each congested level, replacing `field_frac` where set: a field
    /// that grows or shrinks with the obstacle count.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_frac_by_level: Option<ByLevel>,
    /// Minimum distance from the start point to any obstacle's swept range (m).
    pub start_clearance_m: f64,
    /// Minimum distance from every target to any obstacle's swept range (m).
    pub target_clearance_m: f64,
    /// Minimum gap between static cylinders (m).
    pub static_gap_m: f64,
    /// Minimum gap between a moving cylinder's range and a static cylinder (m).
    pub dynamic_static_gap_m: f64,
    /// Movement range length (m): uniform in [min, max].
    pub range_len_m: (f64, f64),
    /// Moving obstacles' speed (m/s): uniform in [min, max] per obstacle.
    pub speed_mps: (f64, f64),
    /// "No dynamic obstacle approaches from behind": a moving cylinder whose range comes
    /// within `route_margin_m` of the straight route from the start to a target must
    /// cross that route, |cos(angle between its motion and the route)| <= this value, in
    /// [0, 1]; 1 disables the rule.
    pub route_alignment_max: f64,
    /// Distance from a route within which the alignment rule applies (m).
    pub route_margin_m: f64,
}

impl SuiteRules {
    /// The `dense` suite's rules of a size.
    pub fn dense(size: SuiteSize) -> Self {
        let common = Self {
            side_m: size.side_m(),
            target_ring: 0.85,
            target_arc: 1.0,
            interleave_targets: false,
            targets: 8,
            radius: DEFAULT_CYLINDER_RADIUS,
            field_frac: 1.0,
            field_frac_by_level: None,
            start_clearance_m: 0.4,
            target_clearance_m: 0.3,
            static_gap_m: 0.3,
            dynamic_static_gap_m: 0.1,
            range_len_m: (0.5, 1.2),
            speed_mps: (DEFAULT_OBSTACLE_SPEED, DEFAULT_OBSTACLE_SPEED),
            route_alignment_max: 1.0,
            route_margin_m: 0.0,
        };
        match size {
            SuiteSize::S5 => common,
            SuiteSize::S20 => {
                Self { start_clearance_m: 0.6, target_clearance_m: 0.4, range_len_m: (1.0, 3.0), ..common }
            }
        }
    }

    /// The `paper-v1` suite's rules of a size: the `dense` generator's rules with the
    /// values `trinav calibrate` fitted per size (configs/calibrate/paper-5.toml,
    /// paper-20.toml; docs/evaluation.md). The moving obstacles' mean speed is half the
    /// UAV's (the paper's statement) and they cross the routes instead of following them
    /// (its "not from behind").
    pub fn paper_v1(size: SuiteSize) -> Self {
        let dense = Self::dense(size);
        let common =
            Self { interleave_targets: true, speed_mps: (0.15, 0.35), route_alignment_max: 0.5, ..dense };
        let fit = match size {
            SuiteSize::S5 => PAPER_FIT_5,
            SuiteSize::S20 => PAPER_FIT_20,
        };
        Self {
            target_ring: fit.target_ring,
            target_arc: fit.target_arc,
            start_clearance_m: fit.start_clearance_m,
            target_clearance_m: fit.target_clearance_m,
            route_margin_m: fit.route_margin_m,
            ..common
        }
    }

    /// The `paper` suite's rules of a size: `paper-v1`'s with the obstacle field's extent
    /// fitted per congestion level (configs/calibrate/paper-levels-*.toml,
    /// docs/evaluation.md).
    pub fn paper(size: SuiteSize) -> Self {
        let field = match size {
            SuiteSize::S5 => PAPER_FIELD_5,
            SuiteSize::S20 => PAPER_FIELD_20,
        };
        Self { field_frac_by_level: Some(field), ..Self::paper_v1(size) }
    }

    /// The rules a cell of `level` is generated under: `field_frac` replaced by the
    /// level's where `field_frac_by_level` is set.
    pub fn at_level(&self, level: Level) -> Self {
        let field_frac = self.field_frac_by_level.and_then(|f| f.get(level)).unwrap_or(self.field_frac);
        Self { field_frac, field_frac_by_level: None, ..*self }
    }

    /// Half-side of the targets' square (m).
    pub fn ring_half_m(&self) -> f64 {
        self.target_ring * 0.5 * self.side_m
    }

    /// Half-side of the square the obstacles are placed in (m).
    pub fn field_half_m(&self) -> f64 {
        self.field_frac * (self.ring_half_m() - self.target_clearance_m - self.radius)
    }

    /// Validates every field; errors name the field and its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("side_m", self.side_m)?;
        check_positive_at_most("target_ring", self.target_ring, 1.0)?;
        check_positive_at_most("target_arc", self.target_arc, 1.0)?;
        if !(1..=64).contains(&self.targets) {
            return Err(ConfigError::new(
                "targets",
                format!("{} is outside the allowed range 1..=64", self.targets),
            ));
        }
        check_positive_at_most("radius", self.radius, 0.25 * self.side_m)?;
        let half = 0.5 * self.side_m;
        // The vehicle's disc must not start inside an obstacle, nor a target's capture disc
        // lie inside one: both are at most MIN_POINT_CLEARANCE_M in radius.
        check_range("start_clearance_m", self.start_clearance_m, MIN_POINT_CLEARANCE_M, half)?;
        check_range("target_clearance_m", self.target_clearance_m, MIN_POINT_CLEARANCE_M, half)?;
        check_range("static_gap_m", self.static_gap_m, 0.0, half)?;
        check_range("dynamic_static_gap_m", self.dynamic_static_gap_m, 0.0, half)?;
        check_pair("range_len_m", self.range_len_m, 0.0, self.side_m)?;
        check_pair("speed_mps", self.speed_mps, 1e-3, 5.0)?;
        check_range("route_alignment_max", self.route_alignment_max, 0.0, 1.0)?;
        check_range("route_margin_m", self.route_margin_m, 0.0, self.side_m)?;
        let inner = self.ring_half_m() - self.target_clearance_m - self.radius;
        // The largest field whose obstacles stay inside the workspace, rounded down to the
        // shown precision so that the error's bound is itself allowed.
        let max_frac =
            if inner > 0.0 { ((half - self.radius) / inner * 1e3).floor() / 1e3 } else { f64::INFINITY };
        check_positive_at_most("field_frac", self.field_frac, max_frac)?;
        if let Some(f) = self.field_frac_by_level {
            for (level, v) in f.levels() {
                check_positive_at_most(&format!("field_frac_by_level.{level}"), v, max_frac)?;
            }
        }
        if self.field_half_m() <= 0.0 {
            return Err(ConfigError::new(
                "target_clearance_m",
                format!(
                    "leaves no room for obstacles inside the ring (half-side {:.3} m, radius {} m)",
                    self.ring_half_m(),
                    self.radius
                ),
            ));
        }
        Ok(())
    }
}

/// A value for each congested level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ByLevel {
    /// Low congestion.
    pub low: f64,
    /// Moderate congestion.
    pub moderate: f64,
    /// High congestion.
    pub high: f64,
}

impl ByLevel {
    /// The value of a congested level; `None` for the empty one.
    pub fn get(&self, level: Level) -> Option<f64> {
        match level {
            Level::None => None,
            Level::Low => Some(self.low),
            Level::Moderate => Some(self.moderate),
            Level::High => Some(self.high),
        }
    }

    /// Each congested level with its value, in increasing congestion.
    pub fn levels(&self) -> [(Level, f64); 3] {
        [(Level::Low, self.low), (Level::Moderate, self.moderate), (Level::High, self.high)]
    }
}

/// Smallest start and target clearance (m): the capture radius, which also exceeds the
/// default body radius.
pub const MIN_POINT_CLEARANCE_M: f64 = DEFAULT_CAPTURE_RADIUS;

/// The fitted values of one size of the `paper-v1` suite (and `paper`'s, but for the field
/// extent): the best candidates of
/// `trinav calibrate --space configs/calibrate/paper-5.toml,configs/calibrate/paper-20.toml`.
struct PaperFit {
    target_ring: f64,
    target_arc: f64,
    start_clearance_m: f64,
    target_clearance_m: f64,
    route_margin_m: f64,
}

/// 5 x 5 m: targets on the half of a 2.125 m ring that lies ahead, obstacles at least 1.2 m
/// from the start.
const PAPER_FIT_5: PaperFit = PaperFit {
    target_ring: 0.85,
    target_arc: 0.5,
    start_clearance_m: 1.2,
    target_clearance_m: 0.15,
    route_margin_m: 0.5,
};
/// 20 x 20 m: targets all around a 7.2 m ring.
const PAPER_FIT_20: PaperFit = PaperFit {
    target_ring: 0.72,
    target_arc: 1.0,
    start_clearance_m: 0.6,
    target_clearance_m: 0.4,
    route_margin_m: 1.0,
};

/// 5 x 5 m field extents per level (`paper`), the best candidates of
/// configs/calibrate/levels/5-*.toml: the two or four obstacles of low and moderate
/// inside the ring, the eight of high spread past it toward the walls.
const PAPER_FIELD_5: ByLevel = ByLevel { low: 0.8, moderate: 0.875, high: 1.225 };
/// 20 x 20 m field extents per level (`paper`), the best candidates of
/// configs/calibrate/levels/20-*.toml.
const PAPER_FIELD_20: ByLevel = ByLevel { low: 1.2, moderate: 0.8, high: 0.95 };

fn check_pair(field: &str, (lo, hi): (f64, f64), min: f64, max: f64) -> Result<(), ConfigError> {
    check_range(&format!("{field}[0]"), lo, min, max)?;
    check_range(&format!("{field}[1]"), hi, lo, max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::suite::Suite;

    #[test]
    fn bad_rules_are_refused_by_name() {
        let ok = SuiteRules::paper(SuiteSize::S5);
        for s in Suite::ALL {
            for size in SuiteSize::ALL {
                if let Some(r) = s.rules(size) {
                    r.validate().unwrap();
                }
            }
        }
        let wide = ByLevel { low: 1.0, moderate: 1.0, high: 1.4 };
        let cases: [(SuiteRules, &str); 8] = [
            (SuiteRules { target_arc: 0.0, ..ok }, "target_arc"),
            (SuiteRules { field_frac: 1.4, ..ok }, "field_frac"),
            (SuiteRules { field_frac: 0.0, ..ok }, "field_frac"),
            (SuiteRules { field_frac_by_level: Some(wide), ..ok }, "field_frac_by_level.high"),
            (SuiteRules { speed_mps: (0.3, 0.2), ..ok }, "speed_mps[1]"),
            (SuiteRules { route_alignment_max: f64::NAN, ..ok }, "route_alignment_max"),
            (SuiteRules { target_clearance_m: 2.2, ..ok }, "target_clearance_m"),
            (SuiteRules { target_clearance_m: 0.0, ..ok }, "target_clearance_m"),
        ];
        for (r, field) in cases {
            assert_eq!(r.validate().unwrap_err().field, field);
        }
    }
}
