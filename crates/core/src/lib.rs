//! trinav-core: the shared vocabulary of trinav.
//!
//! Conventions (SPEC section 2): SI units; world frame x, y horizontal, z up; yaw
//! counter-clockwise from +x; body frame FLU (x forward, y left). Angles are wrapped to
//! (-pi, pi].
#![warn(missing_docs)]

pub mod angle;
pub mod beam;
pub mod error;
pub mod geometry;
pub mod io;
pub mod planner;
pub mod pose;

pub use angle::wrap_angle;
pub use beam::{Beam, RangeReading};
pub use error::ConfigError;
pub use geometry::{Circle, Segment, Shape, Vec2};
pub use planner::{ConstantPlanner, GoalPlanner, GoalPlannerConfig, Planner, PlannerInput, WorldOracle};
pub use pose::Pose2;
