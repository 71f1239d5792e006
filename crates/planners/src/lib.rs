//! trinav-planners: classical planners on sparse range inputs.
//!
//! Every planner implements [`trinav_core::Planner`] and is built from a documented,
//! validated `...Config`:
//!
//! - [`Mpc`] — the paper's primary baseline: receding-horizon optimisation of the yaw-rate
//!   sequence, solved by PANOC (optimization_engine) with box constraints; obstacles are the
//!   isolated points given by the range readings.
//! - [`Dwa`] — Dynamic Window Approach on the same range-derived points.
//! - [`Apf`] — Artificial Potential Field with a heading controller.
//! - [`Oracle`] — sees every obstacle's true shape and motion (an upper bound).
//! - [`TrackSearch`] — the oracle's search over the moving discs a [`Tracker`] infers from
//!   the readings alone (beyond the paper).
//! - [`SShape`] — the paper's S-shape active-sensing wrapper around any planner.
//! - [`Geofence`] — keeps any planner inside the workspace (beyond the paper).
//! - [`Shield`] — a minimal-intervention safety filter on the range-derived points around
//!   any planner (beyond the paper).
//!
//! Only [`Oracle`] reads [`trinav_core::PlannerInput::oracle`]. See `docs/planners.md` for
//! each planner's model, cost and parameters.
#![warn(missing_docs)]

pub mod apf;
pub mod dwa;
pub mod fixed_returns;
pub mod geofence;
pub mod hit_memory;
pub mod mpc;
pub mod oracle;
pub mod oracle_seen;
pub mod s_shape;
pub mod shield;
pub mod track_search;
pub mod tracker;
mod unicycle;

pub use apf::{Apf, ApfConfig};
pub use dwa::{Dwa, DwaConfig};
pub use geofence::{Geofence, GeofenceConfig, Rect};
pub use hit_memory::{HitMemory, HitMemoryConfig, HitPoint};
pub use mpc::{Mpc, MpcConfig, MpcStats};
pub use oracle::{Oracle, OracleConfig};
pub use oracle_seen::{OracleSeen, SeenSet, SeenView, StillSet};
pub use s_shape::{SShape, SShapeConfig};
pub use shield::{SafetyFilter, Shield, ShieldConfig};
pub use track_search::{TrackSearch, TrackSearchConfig};
pub use tracker::{TrackEstimate, TrackedDisc, TrackedWorld, Tracker, TrackerConfig};

/// What the unit tests of several planners build their inputs from.
#[cfg(test)]
pub(crate) mod test_support {
    use trinav_core::{Beam, PlannerInput, Pose2, RangeReading, Vec2};

    /// A step's input at time `t` (s): the default vehicle (0.5 m/s, +-1 rad/s, 0.1 s
    /// period, 4 m range), target at (2, 0).
    pub(crate) fn input<'a>(
        t: f64,
        pose: Pose2,
        ranges: &'a [RangeReading],
        beams: &'a [Beam],
    ) -> PlannerInput<'a> {
        PlannerInput {
            t,
            step: (t / 0.1).round() as usize,
            pose,
            ranges,
            beams,
            max_range: 4.0,
            target: Vec2::new(2.0, 0.0),
            speed: 0.5,
            r_min: -1.0,
            r_max: 1.0,
            dt: 0.1,
            oracle: None,
        }
    }
}
