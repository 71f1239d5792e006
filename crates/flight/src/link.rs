//! The vehicle-link seam: what the flight loop needs from a Crazyflie, whatever carries
//! it (crazyflie-lib over a radio or UDP, or the simulator in-process).

use crate::sim_vehicle::{RangeSample, StateEstimate, VehicleCommand};
use serde::Serialize;

/// What a vehicle reports about itself before takeoff.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleInfo {
    /// CRTP protocol version of its firmware.
    pub protocol_version: u8,
    /// `deck.bcMultiranger` reads 1.
    pub multiranger: bool,
    /// `deck.bcFlow2` reads 1.
    pub flow_deck: bool,
}

/// New telemetry since the last poll (the latest sample of each log block, if any).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Telemetry {
    /// `stateEstimate.*` and `pm.vbat`.
    pub state: Option<StateEstimate>,
    /// `range.front/left/right`.
    pub ranges: Option<RangeSample>,
}

/// Link statistics written to the trace.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct LinkStats {
    /// Setpoints sent.
    pub commands_sent: u64,
    /// State log samples received.
    pub state_samples: u64,
    /// Range log samples received.
    pub range_samples: u64,
    /// The radio's link quality (0-1), where the link reports one.
    pub link_quality: Option<f32>,
}

/// A link failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkError {
    /// The link is gone (the radio lost the vehicle, the connection closed).
    #[error("link lost: {0}")]
    Lost(String),
    /// Anything else the link reports.
    #[error("link error: {0}")]
    Other(String),
}

/// A connected vehicle. Time is the host's clock in seconds from an arbitrary origin.
pub trait VehicleLink {
    /// Where it is connected (a URI, or `in-process`).
    fn describe(&self) -> String;
    /// Firmware and deck facts, read at connection.
    fn info(&self) -> VehicleInfo;
    /// The host clock (s).
    fn now(&self) -> f64;
    /// Waits until the host clock reads `t` (returns at once if it already does).
    fn wait_until(&mut self, t: f64);
    /// Telemetry received since the last call.
    fn poll(&mut self) -> Result<Telemetry, LinkError>;
    /// Sends one command (a hover setpoint or stop).
    fn send(&mut self, cmd: VehicleCommand) -> Result<(), LinkError>;
    /// Counters so far.
    fn stats(&self) -> LinkStats;
}
