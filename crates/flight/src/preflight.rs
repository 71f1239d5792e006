//! The checks before takeoff: the scenario's beams are the Multi-ranger's, the firmware and
//! decks are the ones the loop needs, telemetry arrives, and the vehicle is charged, on the
//! floor and where the scenario starts. A failed check arms nothing.

use crate::config::FlightConfig;
use crate::flight::{FlightError, SUPPORTED_PROTOCOLS};
use crate::link::{VehicleInfo, VehicleLink};
use crate::sim_vehicle::{RangeSample, StateEstimate};
use trinav_core::ConfigError;
use trinav_sim::Scenario;

/// The Multi-ranger geometry: front, left, right.
pub(crate) fn check_beams(sc: &Scenario) -> Result<(), ConfigError> {
    let b = &sc.sensors.beams;
    let want = [0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2];
    if b.len() != 3 || b.iter().zip(want).any(|(b, w)| (b.angle - w).abs() > 1e-6) {
        return Err(ConfigError::new(
            "sensors.beams",
            "a flight reads the Multi-ranger's front, left and right beams: the scenario must have exactly \
             three beams at 0, +pi/2, -pi/2 rad",
        ));
    }
    Ok(())
}

pub(crate) fn preflight_info(info: &VehicleInfo) -> Result<(), FlightError> {
    if !SUPPORTED_PROTOCOLS.contains(&info.protocol_version) {
        return Err(FlightError::Preflight(format!(
            "the firmware speaks CRTP protocol version {}; trinav fly needs {} to {} (crazyflie-firmware 2026.04 or \
             newer): update the firmware",
            info.protocol_version,
            SUPPORTED_PROTOCOLS.start(),
            SUPPORTED_PROTOCOLS.end()
        )));
    }
    let mut missing = Vec::new();
    if !info.multiranger {
        missing.push("the Multi-ranger deck (deck.bcMultiranger = 0)");
    }
    if !info.flow_deck {
        missing.push("the Flow deck v2 (deck.bcFlow2 = 0)");
    }
    if !missing.is_empty() {
        return Err(FlightError::Preflight(format!(
            "{} not detected: attach the deck(s) and power-cycle the vehicle",
            missing.join(" and ")
        )));
    }
    Ok(())
}

pub(crate) fn first_telemetry(
    link: &mut dyn VehicleLink,
    cfg: &FlightConfig,
) -> Result<(StateEstimate, RangeSample), FlightError> {
    let t0 = link.now();
    let (mut state, mut ranges) = (None, None);
    while state.is_none() || ranges.is_none() {
        if link.now() - t0 > cfg.telemetry_timeout_s {
            return Err(FlightError::Preflight(format!(
                "no {} telemetry within {} s (telemetry_timeout_s)",
                if state.is_none() { "state-estimate" } else { "range" },
                cfg.telemetry_timeout_s
            )));
        }
        let tel = link.poll()?;
        state = tel.state.or(state);
        ranges = tel.ranges.or(ranges);
        let t = link.now() + 0.02;
        link.wait_until(t);
    }
    Ok((state.expect("loop exits with a state"), ranges.expect("loop exits with ranges")))
}

pub(crate) fn preflight_state(
    sc: &Scenario,
    cfg: &FlightConfig,
    s: &StateEstimate,
) -> Result<(), FlightError> {
    if s.vbat < cfg.min_battery_v {
        return Err(FlightError::Preflight(format!(
            "battery at {:.2} V, below min_battery_v = {:.2} V: charge it",
            s.vbat, cfg.min_battery_v
        )));
    }
    let d = s.x.hypot(s.y);
    let yaw = s.yaw_deg.to_radians();
    if d > cfg.start_tolerance_m || yaw.abs() > cfg.start_tolerance_yaw {
        return Err(FlightError::Preflight(format!(
            "the vehicle's estimate is ({:.2} m, {:.2} m, {:.1} deg) from where its Flow deck booted; the scenario's \
             start ({:.2}, {:.2}, {:.1} deg) maps onto that boot pose, so the vehicle is {d:.2} m / {:.1} deg away \
             from it (start_tolerance_m = {}, start_tolerance_yaw = {} rad): place it at the start, facing the \
             start yaw, and power-cycle it",
            s.x,
            s.y,
            s.yaw_deg,
            sc.start.x,
            sc.start.y,
            sc.start.yaw.to_degrees(),
            yaw.abs().to_degrees(),
            cfg.start_tolerance_m,
            cfg.start_tolerance_yaw
        )));
    }
    if s.z > 0.15 {
        return Err(FlightError::Preflight(format!(
            "the vehicle reports z = {:.2} m: is it already flying?",
            s.z
        )));
    }
    Ok(())
}
