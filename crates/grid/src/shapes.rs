//! Obstacle shapes as plain numbers (world frame, metres), in the simulator's conventions:
//! what a trace header gives of a world and what a figure draws. They live here, in the
//! crate that depends on nothing, so the trace replay and the figures (trinav-viz) share
//! one definition.

/// A disc: a cylinder seen from above, or a target (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Radius (m).
    pub radius: f64,
}

/// A static wall: the points within `thickness / 2` of the segment (x1, y1)-(x2, y2)
/// (rounded ends), as `trinav_sim::ObstacleSpec::Wall` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// First end x (m).
    pub x1: f64,
    /// First end y (m).
    pub y1: f64,
    /// Second end x (m).
    pub x2: f64,
    /// Second end y (m).
    pub y2: f64,
    /// Full thickness (m).
    pub thickness: f64,
}
