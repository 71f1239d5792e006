//! Settings of a flight: takeoff and landing, and every safety limit.

use serde::{Deserialize, Serialize};
use trinav_core::error::{check_range, ConfigError};

/// Flight settings. Every limit is validated by [`FlightConfig::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlightConfig {
    /// Climb rate of the takeoff ramp (m/s, in (0, 1], default 0.3).
    pub takeoff_speed_m_s: f64,
    /// Give up the takeoff (and land) if the altitude is not within 0.05 m of the
    /// scenario's altitude after this long (s, in (0, 30], default 6).
    pub takeoff_timeout_s: f64,
    /// Descent rate of the landing ramp (m/s, in (0, 1], default 0.25).
    pub land_speed_m_s: f64,
    /// The landing ramp ends here and the motors are stopped (m, in [0, 0.2], default 0.05).
    pub land_final_z_m: f64,
    /// A log block not heard from for this long is stale: hover, then land (s, in
    /// (0, 2], default 0.3).
    pub stale_after_s: f64,
    /// After a stale-data or link abort, hover this long before landing (s, in [0, 5],
    /// default 0.5), so a short glitch costs no altitude.
    pub hover_before_land_s: f64,
    /// Land when the position predicted `geofence_lookahead_s` ahead is closer than this
    /// to the workspace edge (m, in [0, 2], default 0.15).
    pub geofence_margin_m: f64,
    /// Prediction horizon of the geofence (s, in [0, 2], default 0.3).
    pub geofence_lookahead_s: f64,
    /// Refuse to take off below this battery voltage (V, in [3.0, 4.3], default 3.7).
    pub min_battery_v: f64,
    /// Land when the battery drops below this in flight (V, in [2.8, 4.2], default 3.1).
    pub land_battery_v: f64,
    /// Refuse to take off when the vehicle's estimate is farther than this from the
    /// scenario's start (which maps onto the Flow deck's boot origin) (m, in (0, 1],
    /// default 0.1).
    pub start_tolerance_m: f64,
    /// ... or its yaw differs by more than this (rad, in (0, pi], default 0.15).
    pub start_tolerance_yaw: f64,
    /// Land when a beam reads no return for this long while the known walls say it must
    /// see one (s, in (0, 10], default 1.0).
    pub beam_fault_after_s: f64,
    /// ... where "must see one" means the known world puts a surface this much inside
    /// the sensor's max range (m, in [0, 4], default 0.3).
    pub beam_fault_margin_m: f64,
    /// Land after this long navigating (s, in (0, 3600]; default: the scenario's
    /// `max_steps` x `dt`).
    pub max_time_s: Option<f64>,
    /// Wait this long for the first telemetry before refusing to take off (s, in
    /// (0, 30], default 3).
    pub telemetry_timeout_s: f64,
}

impl Default for FlightConfig {
    fn default() -> Self {
        Self {
            takeoff_speed_m_s: 0.3,
            takeoff_timeout_s: 6.0,
            land_speed_m_s: 0.25,
            land_final_z_m: 0.05,
            stale_after_s: 0.3,
            hover_before_land_s: 0.5,
            geofence_margin_m: 0.15,
            geofence_lookahead_s: 0.3,
            min_battery_v: 3.7,
            land_battery_v: 3.1,
            start_tolerance_m: 0.1,
            start_tolerance_yaw: 0.15,
            beam_fault_after_s: 1.0,
            beam_fault_margin_m: 0.3,
            max_time_s: None,
            telemetry_timeout_s: 3.0,
        }
    }
}

fn check_pos(field: &str, v: f64, hi: f64) -> Result<(), ConfigError> {
    if v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(field, format!("must be in (0, {hi}], got {v}")))
    }
}

impl FlightConfig {
    /// Validates; errors name the field and its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_pos("takeoff_speed_m_s", self.takeoff_speed_m_s, 1.0)?;
        check_pos("takeoff_timeout_s", self.takeoff_timeout_s, 30.0)?;
        check_pos("land_speed_m_s", self.land_speed_m_s, 1.0)?;
        check_range("land_final_z_m", self.land_final_z_m, 0.0, 0.2)?;
        check_pos("stale_after_s", self.stale_after_s, 2.0)?;
        check_range("hover_before_land_s", self.hover_before_land_s, 0.0, 5.0)?;
        check_range("geofence_margin_m", self.geofence_margin_m, 0.0, 2.0)?;
        check_range("geofence_lookahead_s", self.geofence_lookahead_s, 0.0, 2.0)?;
        check_range("min_battery_v", self.min_battery_v, 3.0, 4.3)?;
        check_range("land_battery_v", self.land_battery_v, 2.8, 4.2)?;
        check_pos("start_tolerance_m", self.start_tolerance_m, 1.0)?;
        check_pos("start_tolerance_yaw", self.start_tolerance_yaw, std::f64::consts::PI)?;
        check_pos("beam_fault_after_s", self.beam_fault_after_s, 10.0)?;
        check_range("beam_fault_margin_m", self.beam_fault_margin_m, 0.0, 4.0)?;
        if let Some(t) = self.max_time_s {
            check_pos("max_time_s", t, 3600.0)?;
        }
        check_pos("telemetry_timeout_s", self.telemetry_timeout_s, 30.0)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        FlightConfig::default().validate().unwrap();
        let e = FlightConfig { stale_after_s: 0.0, ..Default::default() }.validate().unwrap_err();
        assert!(e.to_string().contains("stale_after_s") && e.to_string().contains("(0, 2]"), "{e}");
        let e = FlightConfig { geofence_margin_m: -1.0, ..Default::default() }.validate().unwrap_err();
        assert!(e.to_string().contains("geofence_margin_m"), "{e}");
        let e = FlightConfig { max_time_s: Some(f64::NAN), ..Default::default() }.validate().unwrap_err();
        assert!(e.to_string().contains("max_time_s"), "{e}");
    }
}
