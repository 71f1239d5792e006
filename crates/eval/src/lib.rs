//! trinav-eval: metrics, the suite runner with resume, summary tables and the paper
//! reproduction report.
#![warn(missing_docs)]

pub mod calibrate;
/// The output-file primitives live in trinav-core; this alias keeps `trinav_eval::io`
/// paths in the binary's train command working until it names `trinav_core::io`.
pub use trinav_core::io;
pub mod manifest;
pub mod method;
pub mod metrics;
pub mod paper;
pub mod registry;
pub mod reproduce;
pub mod runner;
pub mod summary;
