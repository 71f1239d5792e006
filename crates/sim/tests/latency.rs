//! Command latency (`vehicle.command_latency_s`): a command takes effect that long after
//! it is issued; until then the previous one (or, at the start, flying straight) holds.

use trinav_core::{Planner, PlannerInput};
use trinav_sim::{run_episode, DynamicsKind, Scenario, Sim, SimOptions};

struct TurnLeft;
impl Planner for TurnLeft {
    fn plan(&mut self, _: &PlannerInput<'_>) -> f64 {
        1.0
    }
    fn name(&self) -> String {
        "turn-left".into()
    }
}

fn world(latency: f64) -> Scenario {
    let text = format!(
        "name = \"latency\"\nworkspace = {{ x_min = -5.0, x_max = 5.0, y_min = -5.0, y_max = 5.0 }}\n\
         start = {{ x = 0.0, y = 0.0, yaw = 0.0 }}\ntargets = [{{ x = 4.0, y = 4.0 }}]\n\
         episode = {{ max_steps = 6 }}\nvehicle = {{ command_latency_s = {latency} }}\n"
    );
    Scenario::from_toml_str(&text).unwrap()
}

fn yaws(latency: f64, dynamics: DynamicsKind) -> Vec<f64> {
    let sc = world(latency);
    let mut sim = Sim::new(&sc, 0, &SimOptions { dynamics, sensor_noise: false, seed: 0 }).unwrap();
    let ep = run_episode(&mut sim, &mut TurnLeft).unwrap();
    ep.records.iter().skip(1).map(|r| r.yaw).chain([ep.final_state.yaw]).collect()
}

#[test]
fn a_late_command_leaves_the_heading_alone_until_it_arrives() {
    // 0.25 s: periods 1 and 2 fly straight, period 3 turns for its last 0.05 s.
    let y = yaws(0.25, DynamicsKind::Kinematic);
    assert_eq!(&y[..2], &[0.0, 0.0], "{y:?}");
    assert!(y[2] > 0.0 && y[2] < yaws(0.0, DynamicsKind::Kinematic)[0], "{y:?}");
    // A whole period: the first period flies straight, the rest is the undelayed episode
    // one period later.
    let (d, none) = (yaws(0.1, DynamicsKind::Kinematic), yaws(0.0, DynamicsKind::Kinematic));
    assert_eq!(d[0], 0.0);
    assert!((d[2] - none[1]).abs() < 1e-12, "{d:?} vs {none:?}");
    // The quadrotor model holds its heading too while the command is in flight.
    let q = yaws(0.2, DynamicsKind::Quadrotor);
    assert!(q[0].abs() < 1e-3 && q[1].abs() < 1e-3 && q[3] > 0.05, "{q:?}");
}

#[test]
fn latency_is_validated_by_name_and_absent_from_files_when_zero() {
    let mut sc = world(0.0);
    sc.vehicle.command_latency_s = 2.0;
    let msg = Scenario::from_toml_str(&sc.to_toml_string()).unwrap_err().to_string();
    assert!(msg.contains("vehicle.command_latency_s") && msg.contains("[0, 1]"), "{msg}");
    assert!(!world(0.0).to_toml_string().contains("command_latency_s"));
    assert!(world(0.3).to_toml_string().contains("command_latency_s = 0.3"));
}
