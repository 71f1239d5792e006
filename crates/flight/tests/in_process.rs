//! Flights against the simulated vehicle in-process (virtual clock): the lab scenarios,
//! every fault the flight loop must survive, and the checks that refuse to take off.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use trinav_core::{ConstantPlanner, Planner};
use trinav_flight::{
    fly, EndReason, FaultConfig, FlightConfig, FlightError, FlightSummary, InProcessLink, Mission,
    SimVehicle, SitlConfig, VehicleReport,
};
use trinav_planners::{Mpc, MpcConfig};
use trinav_sim::Scenario;

fn lab(name: &str) -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/lab").join(name)).unwrap()
}

/// One flight per lab scenario: the target MPC reaches in the simulator (docs/flight.md
/// lists all twelve).
const LAB_FLIGHTS: [(&str, usize); 4] =
    [("empty.toml", 0), ("one-static.toml", 0), ("four-static.toml", 1), ("pendulum.toml", 1)];

#[test]
#[ignore = "survey for docs/flight.md: cargo test -p trinav-flight --test in_process -- --ignored --nocapture"]
fn survey_mpc_on_every_lab_target() {
    for name in ["empty.toml", "one-static.toml", "four-static.toml", "pendulum.toml"] {
        let sc = lab(name);
        for target in 0..sc.targets.len() {
            let r = flight(&sc, target, quiet(), mpc(), None, None).unwrap();
            println!(
                "{name} target {target}: {} ({}) contacts {:?} min clearance {:?} steps {}",
                r.summary.end_reason,
                r.summary.detail,
                r.vehicle.contacts,
                r.vehicle.min_clearance_m,
                r.summary.records.len()
            );
        }
    }
}

fn mpc() -> Box<dyn Planner> {
    Box::new(Mpc::new(MpcConfig::default()).unwrap())
}

struct Run {
    summary: FlightSummary,
    vehicle: VehicleReport,
}

fn flight(
    sc: &Scenario,
    target: usize,
    sitl: SitlConfig,
    mut planner: Box<dyn Planner>,
    stop_at: Option<f64>,
    trace: Option<PathBuf>,
) -> Result<Run, FlightError> {
    let mut link = InProcessLink::new(SimVehicle::new(sc, &sitl).unwrap());
    let stop = Arc::new(AtomicBool::new(false));
    if let Some(t) = stop_at {
        link.raise_at(t, stop.clone());
    }
    let mission = Mission { scenario: sc, target_index: target, dry_run: false, trace };
    let summary = fly(&mut link, planner.as_mut(), &mission, &FlightConfig::default(), &stop, &mut |_| {})?;
    // Let the supervisor and gravity finish whatever the host left undone.
    let t = link.vehicle().time() + 3.0;
    link.idle_until(t);
    Ok(Run { summary, vehicle: link.vehicle().report().clone() })
}

fn assert_safe_landing(r: &Run) {
    assert_eq!(r.summary.landed, Some(true), "landed: {:?} ({})", r.summary.landed, r.summary.detail);
    assert!(r.vehicle.contacts.is_empty(), "touched obstacles {:?}", r.vehicle.contacts);
    assert!(r.vehicle.falls.is_empty(), "fell from {:?}", r.vehicle.falls);
    assert_eq!(r.vehicle.landings, 1);
    assert!(!r.vehicle.flying);
}

fn quiet() -> SitlConfig {
    SitlConfig { sensor_noise: true, ..Default::default() }
}

#[test]
fn mpc_flies_every_lab_scenario_to_its_first_target_and_lands() {
    for (name, target) in LAB_FLIGHTS {
        let sc = lab(name);
        let r = flight(&sc, target, quiet(), mpc(), None, None).unwrap();
        assert_eq!(r.summary.end_reason, EndReason::TargetReached, "{name}: {}", r.summary.detail);
        assert_safe_landing(&r);
        assert!(r.vehicle.max_z > 0.25, "{name}: climbed to {}", r.vehicle.max_z);
    }
}

#[test]
fn a_one_second_link_drop_mid_flight_ends_in_a_landing() {
    let sc = lab("empty.toml");
    let faults = FaultConfig { link_drop_at_s: Some(2.5), link_drop_for_s: Some(1.0), ..Default::default() };
    let r = flight(&sc, 0, SitlConfig { faults, ..quiet() }, mpc(), None, None).unwrap();
    assert_eq!(r.summary.end_reason, EndReason::LinkLost, "{}", r.summary.detail);
    assert_safe_landing(&r);
    // The vehicle held the last setpoint, then levelled out, before the link came back.
    assert_eq!(r.vehicle.level_outs, 1);
}

#[test]
fn a_stale_range_log_ends_in_a_landing() {
    let sc = lab("one-static.toml");
    let faults = FaultConfig { ranges_stale_at_s: Some(2.0), ..Default::default() };
    let r = flight(&sc, 0, SitlConfig { faults, ..quiet() }, mpc(), None, None).unwrap();
    assert_eq!(r.summary.end_reason, EndReason::StaleRanges, "{}", r.summary.detail);
    assert_safe_landing(&r);
}

#[test]
fn a_beam_stuck_at_no_return_ends_in_a_landing() {
    let sc = lab("empty.toml");
    let faults = FaultConfig { stuck_beam: Some(0), stuck_beam_at_s: 1.5, ..Default::default() };
    let r = flight(&sc, 0, SitlConfig { faults, ..quiet() }, mpc(), None, None).unwrap();
    assert_eq!(r.summary.end_reason, EndReason::BeamFault, "{}", r.summary.detail);
    assert!(r.summary.detail.contains("beam 0"), "{}", r.summary.detail);
    assert_safe_landing(&r);
}

#[test]
fn a_geofence_breach_ends_in_a_landing_inside_the_room() {
    let sc = lab("empty.toml");
    let r = flight(&sc, 0, quiet(), Box::new(ConstantPlanner(0.6)), None, None).unwrap();
    assert_eq!(r.summary.end_reason, EndReason::Geofence, "{}", r.summary.detail);
    assert_safe_landing(&r);
}

#[test]
fn ctrl_c_stops_and_lands() {
    let sc = lab("one-static.toml");
    let r = flight(&sc, 0, quiet(), mpc(), Some(2.5), None).unwrap();
    assert_eq!(r.summary.end_reason, EndReason::UserStop);
    assert_safe_landing(&r);
}

#[test]
fn the_trace_is_in_the_project_format_and_says_why_it_ended() {
    let sc = lab("empty.toml");
    let dir = std::env::temp_dir().join(format!("trinav-flight-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("flight.jsonl");
    let faults = FaultConfig { ranges_stale_at_s: Some(2.0), ..Default::default() };
    let r = flight(&sc, 0, SitlConfig { faults, ..quiet() }, mpc(), None, Some(path.clone())).unwrap();
    let tr = trinav_sim::read_trace(&path).unwrap();
    assert_eq!(tr.steps.len(), r.summary.records.len());
    assert_eq!(tr.header.scenario, "lab-empty");
    assert_eq!(tr.outcome.unwrap().termination, trinav_sim::Termination::Timeout);
    let text = std::fs::read_to_string(&path).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(last["flight"]["end_reason"], "stale_ranges");
    assert_eq!(last["flight"]["landed"], true);
    let first: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(first["flight"]["link"], "in-process simulator");
    let _ = std::fs::remove_dir_all(&dir);
}

fn refused(sitl: SitlConfig) -> (String, VehicleReport) {
    let sc = lab("empty.toml");
    let mut link = InProcessLink::new(SimVehicle::new(&sc, &sitl).unwrap());
    let stop = AtomicBool::new(false);
    let mission = Mission { scenario: &sc, target_index: 0, dry_run: false, trace: None };
    let err =
        fly(&mut link, mpc().as_mut(), &mission, &FlightConfig::default(), &stop, &mut |_| {}).unwrap_err();
    (err.to_string(), link.vehicle().report().clone())
}

#[test]
fn bad_vehicles_are_refused_before_takeoff() {
    let cases = [
        (SitlConfig { protocol_version: 11, ..Default::default() }, "protocol version 11"),
        (SitlConfig { multiranger: false, ..Default::default() }, "Multi-ranger"),
        (SitlConfig { flow_deck: false, ..Default::default() }, "Flow deck"),
        (SitlConfig { battery_v: 3.5, ..Default::default() }, "battery at 3.50 V"),
        (
            SitlConfig { moved_after_boot: [0.4, 0.0, 0.0], ..Default::default() },
            "where its Flow deck booted",
        ),
    ];
    for (cfg, want) in cases {
        let (msg, report) = refused(cfg);
        assert!(msg.starts_with("not taking off") && msg.contains(want), "{msg}");
        assert_eq!(report.takeoffs, 0, "{want}: took off");
    }
}

#[test]
fn a_dry_run_never_arms() {
    let sc = lab("empty.toml");
    let mut link = InProcessLink::new(SimVehicle::new(&sc, &SitlConfig::default()).unwrap());
    let stop = AtomicBool::new(false);
    let mission = Mission { scenario: &sc, target_index: 0, dry_run: true, trace: None };
    let cfg = FlightConfig { max_time_s: Some(1.0), ..Default::default() };
    let mut lines = 0;
    let s = fly(&mut link, mpc().as_mut(), &mission, &cfg, &stop, &mut |l| {
        lines += l.contains("not sent") as usize
    })
    .unwrap();
    assert_eq!(s.end_reason, EndReason::DryRun);
    assert!(lines >= 9, "{lines} commands printed");
    assert_eq!(link.vehicle().report().takeoffs, 0);
    assert_eq!(s.stats.commands_sent, 0);
}
