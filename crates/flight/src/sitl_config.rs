//! Settings of the simulated Crazyflie (`trinav sitl`, and the in-process link of tests).

use serde::{Deserialize, Serialize};
use trinav_core::error::{check_range, ConfigError};
use trinav_sim::DynamicsKind;

/// Scheduled faults, for testing the host's safety monitors. Times are seconds after the
/// vehicle's takeoff (its first hover setpoint).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultConfig {
    /// The link drops (no packet either way) from this time (s; default none).
    pub link_drop_at_s: Option<f64>,
    /// ... for this long (s, in (0, 600], default 1.0).
    pub link_drop_for_s: Option<f64>,
    /// The range log block stops sending from this time (s; default none); the state
    /// block goes on.
    pub ranges_stale_at_s: Option<f64>,
    /// This beam (0 front, 1 left, 2 right) reads 32767 (no return) from
    /// `stuck_beam_at_s` on, forever (default none).
    pub stuck_beam: Option<usize>,
    /// When the stuck beam starts (s, default 0).
    pub stuck_beam_at_s: f64,
}

impl FaultConfig {
    /// Duration of the link drop (s).
    pub fn link_drop_duration(&self) -> f64 {
        self.link_drop_for_s.unwrap_or(1.0)
    }

    /// Validates; errors name `faults.<field>`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (f, v) in [
            ("faults.link_drop_at_s", self.link_drop_at_s),
            ("faults.ranges_stale_at_s", self.ranges_stale_at_s),
        ] {
            if let Some(v) = v {
                check_range(f, v, 0.0, 3600.0)?;
            }
        }
        if let Some(d) = self.link_drop_for_s {
            if !(d > 0.0 && d <= 600.0) {
                return Err(ConfigError::new(
                    "faults.link_drop_for_s",
                    format!("must be in (0, 600] s, got {d}"),
                ));
            }
        }
        if let Some(b) = self.stuck_beam {
            if b > 2 {
                return Err(ConfigError::new(
                    "faults.stuck_beam",
                    format!("must be 0 (front), 1 (left) or 2 (right), got {b}"),
                ));
            }
        }
        check_range("faults.stuck_beam_at_s", self.stuck_beam_at_s, 0.0, 3600.0)
    }
}

/// The simulated vehicle: dynamics, sensors, battery, decks, firmware version, link
/// quality and faults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SitlConfig {
    /// Dynamics model (default `quadrotor`: the paper's Eq. (1) with the firmware's PID).
    pub dynamics: DynamicsKind,
    /// Apply the scenario's range noise and dropouts (default true).
    pub sensor_noise: bool,
    /// Seed of the sensor noise and of packet loss (default 0).
    pub seed: u64,
    /// One-way latency added to every packet in both directions (s, in [0, 1], default 0).
    pub latency_s: f64,
    /// Probability that a log-data packet or a setpoint is lost (in [0, 0.5], default 0).
    /// Request/answer traffic (TOCs, parameters, block set-up) is never dropped: the
    /// clients do not retry it over UDP, and a real radio link retransmits it.
    pub packet_loss: f64,
    /// Battery voltage at rest (V, in [2.5, 4.5], default 4.0); it sags by
    /// `battery_sag_v` while the motors run.
    pub battery_v: f64,
    /// Voltage drop while flying (V, in [0, 1], default 0.25).
    pub battery_sag_v: f64,
    /// The Multi-ranger deck is attached (default true).
    pub multiranger: bool,
    /// The Flow deck v2 is attached (default true).
    pub flow_deck: bool,
    /// CRTP protocol version reported (default 12, the 2026.04 firmware; 0-255).
    pub protocol_version: u8,
    /// The vehicle was moved this far after its estimator booted (m, rad), so its
    /// estimate does not start at zero (default none): tests the start-pose check.
    pub moved_after_boot: [f64; 3],
    /// Scheduled faults.
    pub faults: FaultConfig,
}

impl Default for SitlConfig {
    fn default() -> Self {
        Self {
            dynamics: DynamicsKind::Quadrotor,
            sensor_noise: true,
            seed: 0,
            latency_s: 0.0,
            packet_loss: 0.0,
            battery_v: 4.0,
            battery_sag_v: 0.25,
            multiranger: true,
            flow_deck: true,
            protocol_version: 12,
            moved_after_boot: [0.0; 3],
            faults: FaultConfig::default(),
        }
    }
}

impl SitlConfig {
    /// Validates; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("latency_s", self.latency_s, 0.0, 1.0)?;
        check_range("packet_loss", self.packet_loss, 0.0, 0.5)?;
        check_range("battery_v", self.battery_v, 2.5, 4.5)?;
        check_range("battery_sag_v", self.battery_sag_v, 0.0, 1.0)?;
        for (i, v) in self.moved_after_boot.iter().enumerate() {
            check_range(&format!("moved_after_boot[{i}]"), *v, -100.0, 100.0)?;
        }
        self.faults.validate()
    }
}
