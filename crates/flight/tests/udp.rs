//! crazyflie-lib against the SITL server over UDP loopback: the real client path, in real
//! time (each flight takes seconds; waits are bounded, nothing is asserted about timing).

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Duration;
use trinav_flight::cf_link::CrazyflieLink;
use trinav_flight::server::spawn;
use trinav_flight::uri::LinkUri;
use trinav_flight::{fly, EndReason, FaultConfig, FlightConfig, Mission, SimVehicle, SitlConfig};
use trinav_planners::{Mpc, MpcConfig};
use trinav_sim::Scenario;

fn lab(name: &str) -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/lab").join(name)).unwrap()
}

/// One real-time flight at a time (see tests/flight_cli.rs).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

fn connect(addr: std::net::SocketAddr) -> Result<CrazyflieLink, trinav_flight::LinkError> {
    let text = format!("udp://{addr}");
    CrazyflieLink::connect(&text.parse::<LinkUri>().unwrap(), &text, Duration::from_secs(5))
}

#[test]
fn crazyflie_lib_flies_the_sitl_vehicle_to_the_target_and_lands() {
    let _one = serial();
    let sc = lab("one-static.toml");
    let sitl =
        spawn("127.0.0.1:0".parse().unwrap(), SimVehicle::new(&sc, &SitlConfig::default()).unwrap()).unwrap();
    let mut link = connect(sitl.addr).unwrap();
    let mut planner = Mpc::new(MpcConfig::default()).unwrap();
    let stop = AtomicBool::new(false);
    let mission = Mission { scenario: &sc, target_index: 0, dry_run: false, trace: None };
    let s = fly(&mut link, &mut planner, &mission, &FlightConfig::default(), &stop, &mut |_| {}).unwrap();
    drop(link);
    let report = sitl.stop().unwrap();
    assert_eq!(s.end_reason, EndReason::TargetReached, "{}", s.detail);
    assert_eq!(s.landed, Some(true));
    assert!(report.vehicle.contacts.is_empty() && report.vehicle.falls.is_empty(), "{report:?}");
    assert_eq!(report.vehicle.landings, 1);
    assert!(s.stats.state_samples > 50 && s.stats.range_samples > 50, "{:?}", s.stats);
}

#[test]
fn a_link_drop_over_udp_ends_landed() {
    let _one = serial();
    let sc = lab("empty.toml");
    let faults = FaultConfig { link_drop_at_s: Some(2.5), link_drop_for_s: Some(1.0), ..Default::default() };
    let sitl = spawn(
        "127.0.0.1:0".parse().unwrap(),
        SimVehicle::new(&sc, &SitlConfig { faults, ..Default::default() }).unwrap(),
    )
    .unwrap();
    let mut link = connect(sitl.addr).unwrap();
    let mut planner = Mpc::new(MpcConfig::default()).unwrap();
    let stop = AtomicBool::new(false);
    let mission = Mission { scenario: &sc, target_index: 0, dry_run: false, trace: None };
    let s = fly(&mut link, &mut planner, &mission, &FlightConfig::default(), &stop, &mut |_| {}).unwrap();
    drop(link);
    std::thread::sleep(Duration::from_millis(300));
    let report = sitl.stop().unwrap();
    assert_eq!(s.end_reason, EndReason::LinkLost, "{}", s.detail);
    assert!(report.vehicle.contacts.is_empty() && report.vehicle.falls.is_empty(), "{report:?}");
    assert_eq!(report.vehicle.landings, 1, "{report:?}");
}

#[test]
fn an_unreachable_address_is_a_clear_error() {
    // A bound socket that never answers.
    let quiet = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let addr = quiet.local_addr().unwrap();
    let text = format!("udp://{addr}");
    let e = CrazyflieLink::connect(&text.parse::<LinkUri>().unwrap(), &text, Duration::from_millis(700))
        .err()
        .unwrap();
    assert!(e.to_string().contains("no answer within 0.7 s"), "{e}");
}

#[test]
fn a_firmware_with_the_wrong_protocol_is_refused() {
    let sc = lab("empty.toml");
    let cfg = SitlConfig { protocol_version: 9, ..Default::default() };
    let sitl = spawn("127.0.0.1:0".parse().unwrap(), SimVehicle::new(&sc, &cfg).unwrap()).unwrap();
    let e = connect(sitl.addr).err().unwrap();
    assert!(e.to_string().contains("protocol version 9"), "{e}");
    assert_eq!(sitl.stop().unwrap().vehicle.takeoffs, 0);
}
