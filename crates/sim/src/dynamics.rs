//! The dynamics seam: one trait, two models (`kinematic`, `quadrotor`).
//!
//! Every model takes the same setpoint (forward body speed u, lateral v, altitude z,
//! yaw rate r), holds it for one control period and reports the vehicle state and the
//! electrical energy drawn. Frames: world x, y horizontal, z up; body FLU.

use trinav_core::{Pose2, Vec2};

/// Vehicle state in the world frame with body-frame velocities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleState {
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// Altitude (m).
    pub z: f64,
    /// Yaw (rad, CCW from +x, wrapped to (-pi, pi]).
    pub yaw: f64,
    /// Body forward speed (m/s).
    pub u: f64,
    /// Body lateral speed (m/s, +left).
    pub v: f64,
    /// Yaw rate (rad/s, +CCW).
    pub r: f64,
}

impl VehicleState {
    /// Planar pose of this state.
    pub fn pose(&self) -> Pose2 {
        Pose2::new(self.x, self.y, self.yaw)
    }
}

/// Setpoint held for one control period (the Crazyflie hover setpoint: vx, vy, yaw rate, z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Forward body speed (m/s).
    pub u: f64,
    /// Lateral body speed (m/s).
    pub v: f64,
    /// Altitude (m).
    pub z: f64,
    /// Yaw rate (rad/s).
    pub r: f64,
}

/// A vehicle model advanced one control period at a time.
pub trait Dynamics: Send {
    /// Short name (`kinematic`, `quadrotor`).
    fn name(&self) -> &'static str;
    /// Places the vehicle at `pose` and altitude `z`, already in steady flight at forward
    /// speed `u0` (m/s) with zero yaw rate.
    fn reset(&mut self, pose: Pose2, z: f64, u0: f64);
    /// Holds `sp` for `dt` seconds in wind `wind` (world frame, m/s); returns the electrical
    /// energy drawn during the step (J).
    fn step(&mut self, sp: &Setpoint, dt: f64, wind: Vec2) -> f64;
    /// Current state.
    fn state(&self) -> VehicleState;
}

/// Which dynamics model a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum DynamicsKind {
    /// Constant-speed unicycle with a first-order yaw-rate response ([`crate::Kinematic`]).
    #[default]
    Kinematic,
    /// The paper's Eq. (1) rigid-body quadrotor with the Crazyflie cascaded PID.
    Quadrotor,
}

impl DynamicsKind {
    /// Lower-case name (`kinematic`, `quadrotor`).
    pub fn as_str(&self) -> &'static str {
        match self {
            DynamicsKind::Kinematic => "kinematic",
            DynamicsKind::Quadrotor => "quadrotor",
        }
    }
}

impl std::fmt::Display for DynamicsKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for DynamicsKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "kinematic" => Ok(DynamicsKind::Kinematic),
            "quadrotor" => Ok(DynamicsKind::Quadrotor),
            _ => Err(format!("unknown dynamics `{s}`; expected `kinematic` or `quadrotor`")),
        }
    }
}
