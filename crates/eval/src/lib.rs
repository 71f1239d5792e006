//! trinav-eval: metrics, the suite runner with resume, summary tables and the paper
//! reproduction report.
#![warn(missing_docs)]

pub mod calibrate;
pub mod episode_row;
pub mod manifest;
pub mod method;
pub mod metrics;
pub mod paper;
pub mod reactions;
pub mod registry;
pub mod reproduce;
pub mod runner;
pub mod summary;
