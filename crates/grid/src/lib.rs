//! trinav-grid: the behavior grid map of the paper (Algorithms 1 and 2, SPEC section 7),
//! with a faithful mode and an exact fast mode.
//!
//! Sparse range readings become Gaussian "hills" (obstacles, positive) and the target a
//! "valley" (negative) on a robot-centred, heading-aligned n x n grid G that moves with the
//! vehicle and forgets with factor rho; g, its m x m block reduction, is the policy's state.
//!
//! ```
//! use trinav_grid::{BeamSample, GridConfig, GridMap};
//! let mut map = GridMap::new(GridConfig::default()).unwrap();
//! map.reset(0.0, 0.0, 0.0);
//! let front = BeamSample { angle: 0.0, mount_x: 0.0, mount_y: 0.0, range: Some(0.5) };
//! map.step(0.05, 0.0, 0.0, &[front], Some((3.0, 0.0)));
//! assert_eq!(map.features().len(), 64);
//! assert!(map.stats().max > 0.99);
//! ```
//!
//! The crate depends on no other trinav crate. Without the default `std` feature the core
//! builds as `no_std` + `alloc`; `std` adds serde/TOML configs, the NPY writer and replay.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

extern crate alloc;

mod config;
mod error;
mod faithful;
mod fast;
mod grid_map;
mod kernel;
mod pose;
pub mod shapes;
mod types;
pub mod workload;

#[cfg(feature = "std")]
pub mod npy;
#[cfg(feature = "std")]
pub mod replay;

/// Cell values whose magnitude decays below this are set to exactly zero (no subnormal
/// floats, which are two orders of magnitude slower on common CPUs). After a single mark of
/// peak 1 this happens after ln(1e-20) / ln(rho) steps (898 steps at rho = 0.95).
pub const FLUSH: f32 = 1e-20;

pub use config::{Aggregation, GridConfig, GridMode, Reduction, TargetCombine};
pub use error::GridError;
pub use grid_map::GridMap;
pub use pose::Pose;
pub use types::{BeamSample, GridStats};
