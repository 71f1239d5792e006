//! trinav-viz: figures (PNG and SVG via plotters): world renders, grid-map panels,
//! trajectories, training curves and bar charts.
//!
//! Every figure draws from plain data defined here; the one world type is [`World`], in
//! the simulator's conventions (world frame x right, y up, metres; walls as a segment
//! and a full thickness). [`convert`] builds it from a `trinav_sim::Scenario` and a
//! replayed grid trace, and [`figure::write`] writes every figure as PNG and SVG.
#![warn(missing_docs)]

pub mod bars;
pub mod convert;
pub mod curves;
pub mod figure;
pub mod fonts;
pub mod grid_panel;
pub mod legend;
pub mod trajectories;
pub mod world;

pub use figure::FigureFiles;
pub use world::{Disc, MovingDisc, Wall, World};

/// Errors from drawing or writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// The plotting backend failed while writing `path` (includes I/O errors).
    #[error("cannot write figure `{path}`: {message}", path = .path.display())]
    Draw {
        /// The file being written.
        path: std::path::PathBuf,
        /// The backend's message.
        message: String,
    },
    /// Input data cannot be drawn (empty, non-finite, inconsistent sizes).
    #[error("cannot draw `{field}`: {message}")]
    Input {
        /// Offending input.
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl VizError {
    /// An input error naming `field`.
    pub fn input(field: impl Into<String>, message: impl Into<String>) -> Self {
        VizError::Input { field: field.into(), message: message.into() }
    }
}

/// A backend error while drawing; [`figure::write`] adds the path.
#[derive(Debug)]
pub struct DrawError(pub String);

impl DrawError {
    /// Wraps any backend error.
    pub fn of<E: std::fmt::Display>(e: E) -> Self {
        DrawError(e.to_string())
    }
}
