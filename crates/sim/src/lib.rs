//! trinav-sim: vehicle dynamics, range sensors, static and dynamic worlds, scenarios,
//! episodes, traces and energy.
//!
//! The seams are small traits: [`Dynamics`] (a vehicle model), [`RayCaster`] (what a
//! range sensor casts against) and `trinav_core::Planner` (what flies). [`Sim`] ties a
//! [`Scenario`] (data, TOML) to one dynamics model and one target; [`run_episode`] flies a
//! planner through it and keeps [`StepRecord`]s that [`TraceWriter`] writes as JSON Lines.
#![warn(missing_docs)]

pub mod bench;
pub mod dynamics;
pub mod episode;
pub mod family;
pub mod kinematic;
pub mod lab;
pub mod obstacle;
pub mod quadrotor;
pub mod reach;
pub mod scenario;
pub mod sensor;
pub mod sim;
pub mod suite;
pub mod suite_cell;
pub mod suite_rules;
pub mod toml_path;
pub mod trace;
pub mod workspace;
pub mod world;

pub use dynamics::{Dynamics, DynamicsKind, Setpoint, VehicleState};
pub use episode::{
    run_episode, run_episode_with, Contact, DynamicObs, EpisodeOptions, EpisodeSummary, FinalState,
    ObstacleKind, StepRecord, WALL_WARNING_RADIUS_M,
};
pub use family::FamilyRules;
pub use kinematic::{Kinematic, KinematicConfig, KINEMATIC_YAW_TIME_CONSTANT_S};
pub use lab::{lab_room, lab_world};
pub use obstacle::{Motion, ObstacleSpec};
pub use quadrotor::{Quadrotor, QuadrotorConfig};
pub use scenario::{EpisodeConfig, Scenario, ScenarioError, StartPose, Target, VehicleConfig, WindConfig};
pub use sensor::{RangeSensor, SensorConfig};
pub use sim::{make_dynamics, Sim, SimError, SimOptions, StepReport, Termination};
pub use suite::{training_world, Level, Suite, SuiteDescription, SuiteRules, SuiteSize};
pub use trace::{
    read_trace, write_trace, Trace, TraceError, TraceHeader, TraceLine, TraceOutcome, TraceWriter,
};
pub use workspace::Workspace;
pub use world::{RayCaster, World};
