//! End to end: `trinav sitl` and `trinav fly` as separate processes over UDP loopback,
//! as a user without hardware runs them. Each flight takes seconds of real time; every
//! wait is bounded.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_trinav");

/// One flight at a time: the SITL runs in real time, and several at once on a loaded
/// machine could starve each other past the 0.3 s stale-data limit.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Sitl {
    child: Child,
    uri: String,
}

impl Drop for Sitl {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `trinav sitl` on a free port and reads the address it prints.
fn sitl(scenario: &str, extra: &[&str]) -> Sitl {
    let mut child = Command::new(BIN)
        .args(["sitl", "--scenario", scenario, "--port", "0", "--duration", "120"])
        .args(extra)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let uri = line.split_whitespace().last().unwrap_or_default().to_string();
    assert!(uri.starts_with("udp://127.0.0.1:"), "sitl printed `{line}`");
    Sitl { child, uri }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trinav-fly-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn fly(uri: &str, scenario: &str, target: usize, trace: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .args(["fly", "--uri", uri, "--scenario", scenario, "--planner", "mpc", "--json", "--no-key-stop"])
        .args(["--target", &target.to_string(), "--trace", trace.to_str().unwrap()])
        .args(extra)
        .current_dir(root())
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn summary(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "fly failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

fn lab_flight(file: &str, target: usize) {
    let _one = serial();
    let scenario = format!("scenarios/lab/{file}");
    let s = sitl(&scenario, &[]);
    let trace = tmp(&format!("{file}.jsonl"));
    let v = summary(&fly(&s.uri, &scenario, target, &trace, &[]));
    assert_eq!(v["end_reason"], "target_reached", "{v}");
    assert_eq!(v["landed"], true, "{v}");
    // Never inside an obstacle: the known world's clearance from the vehicle centre stays
    // above the collision disc (0.07 m).
    assert!(v["min_clearance_surface_m"].as_f64().unwrap() > 0.07, "{v}");
    let tr = trinav_sim::read_trace(&trace).unwrap();
    assert_eq!(tr.outcome.unwrap().termination, trinav_sim::Termination::Success);
}

#[test]
fn sitl_and_fly_lab_empty() {
    lab_flight("empty.toml", 0);
}

#[test]
fn sitl_and_fly_lab_one_static() {
    lab_flight("one-static.toml", 0);
}

#[test]
fn sitl_and_fly_lab_four_static() {
    lab_flight("four-static.toml", 1);
}

#[test]
fn sitl_and_fly_lab_pendulum() {
    lab_flight("pendulum.toml", 1);
}

#[test]
fn a_stuck_beam_from_the_command_line_lands_and_the_trace_says_why() {
    let _one = serial();
    let scenario = "scenarios/lab/empty.toml";
    let s = sitl(scenario, &["--fault-stuck-beam", "0", "--fault-stuck-beam-at", "1.5"]);
    let trace = tmp("stuck.jsonl");
    let v = summary(&fly(&s.uri, scenario, 0, &trace, &[]));
    assert_eq!(v["end_reason"], "beam_fault", "{v}");
    assert_eq!(v["landed"], true, "{v}");
    let text = std::fs::read_to_string(&trace).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(last["flight"]["end_reason"], "beam_fault");
}

#[test]
fn ctrl_c_lands() {
    let _one = serial();
    let scenario = "scenarios/lab/one-static.toml";
    let s = sitl(scenario, &[]);
    let trace = tmp("ctrlc.jsonl");
    let mut child = Command::new(BIN)
        .args(["fly", "--uri", &s.uri, "--scenario", scenario, "--json", "--no-key-stop"])
        .args(["--trace", trace.to_str().unwrap()])
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once it reports navigating (it prints each phase change on stderr).
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    for line in lines.by_ref() {
        if line.unwrap().contains("navigating") {
            break;
        }
    }
    let st = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(st.success());
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    assert!(rest.iter().any(|l| l.contains("user_stop")), "{rest:?}");
    let v = summary(&child.wait_with_output().unwrap());
    assert_eq!(v["end_reason"], "user_stop", "{v}");
    assert_eq!(v["landed"], true, "{v}");
}

#[test]
fn bad_input_is_refused_with_a_clear_message_and_no_takeoff() {
    let scenario = "scenarios/lab/empty.toml";
    let trace = tmp("bad.jsonl");
    let err = |out: Output| {
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    assert!(err(fly("udp://127.0.0.1", scenario, 0, &trace, &[])).contains("expected udp://HOST:PORT"));
    assert!(err(fly("radio://0/300/2M", scenario, 0, &trace, &[])).contains("channel"));
    assert!(err(fly("udp://127.0.0.1:9", scenario, 7, &trace, &[])).contains("--target 7"));
    // No Crazyradio here (or no USB at all): an error naming the URI, not a panic.
    let radio = err(fly("radio://0/80/2M/E7E7E7E7E7", scenario, 0, &trace, &["--connect-timeout", "1"]));
    assert!(radio.contains("radio://0/80/2M/E7E7E7E7E7") && !radio.contains("panicked"), "{radio}");
    let quiet = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let uri = format!("udp://{}", quiet.local_addr().unwrap());
    assert!(
        err(fly(&uri, scenario, 0, &trace, &["--connect-timeout", "0.5"])).contains("no answer within 0.5 s")
    );
    let s = sitl(scenario, &["--battery", "3.4"]);
    assert!(err(fly(&s.uri, scenario, 0, &trace, &[])).contains("battery at"));
    assert!(err(fly(&s.uri, scenario, 0, &trace, &["--stale-after", "5"])).contains("stale_after_s"));
    assert!(!trace.exists(), "no flight, no trace");
}
