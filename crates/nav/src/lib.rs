//! trinav-nav: the paper's navigation agent. The environment joins the simulator, the
//! behavior grid map and the reward; the learned planner runs a trained policy with its own
//! grid map; presets give the paper's four variants.
#![warn(missing_docs)]

pub mod config;
pub mod env;
pub mod learned;
pub mod meta;
pub mod observer;
pub mod presets;
pub mod privileged;
pub mod reward;
pub mod state;
pub mod teacher;
pub mod train;

pub use config::{Blocker, DensityCurriculum, NavEnvConfig, Randomization, SideWall, WorldDistribution};
pub use env::NavEnv;
pub use learned::{LearnedError, LearnedPlanner};
pub use meta::{EnvMeta, MetaError};
pub use observer::Observer;
pub use teacher::{Teacher, TeacherConfig, TeacherKnowledge};
