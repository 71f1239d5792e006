//! The geofence wrapper in closed loop: it leaves a planner alone away from the edges and
//! keeps it inside the workspace near them.

use trinav_core::{ConstantPlanner, Planner};
use trinav_planners::{Geofence, GeofenceConfig, Rect};
use trinav_sim::{run_episode, DynamicsKind, Scenario, Sim, SimOptions, Termination};

/// 5 x 5 m, no obstacles, start (0, 0) heading +x, target behind the start at (-2, 0).
const BEHIND: &str = r#"
name = "target-behind"
workspace = { x_min = -2.5, x_max = 2.5, y_min = -2.5, y_max = 2.5 }
start = { x = 0.0, y = 0.0, yaw = 0.0 }
targets = [{ x = -2.0, y = 0.0 }]
"#;

fn rect(sc: &Scenario) -> Rect {
    let w = &sc.workspace;
    Rect { x_min: w.x_min, x_max: w.x_max, y_min: w.y_min, y_max: w.y_max }
}

fn fly(sc: &Scenario, p: &mut dyn Planner) -> (Termination, f64) {
    let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: false, seed: 0 };
    let mut sim = Sim::new(sc, 0, &opts).unwrap();
    let ep = run_episode(&mut sim, p).unwrap();
    let w = &sc.workspace;
    let depth = ep
        .records
        .iter()
        .map(|r| (r.x - w.x_min).min(w.x_max - r.x).min(r.y - w.y_min).min(w.y_max - r.y))
        .fold(f64::INFINITY, f64::min);
    (ep.termination, depth)
}

#[test]
fn a_planner_that_would_leave_is_kept_inside() {
    let sc = Scenario::from_toml_str(BEHIND).unwrap();
    // Alone, the straight flyer leaves through the +x edge.
    assert_eq!(fly(&sc, &mut ConstantPlanner(0.0)).0, Termination::Exit);
    // Fenced, it turns back before every edge it meets (it bounces between them until the
    // step limit, or until a bounce happens to cross the target's disc), and its body
    // (0.07 m) never reaches an edge.
    let mut fenced = Geofence::new(GeofenceConfig::default(), rect(&sc), ConstantPlanner(0.0)).unwrap();
    let (term, depth) = fly(&sc, &mut fenced);
    assert!(matches!(term, Termination::Timeout | Termination::Success), "{term:?}");
    assert!(depth > 0.07, "came within {depth} m of the edge");
    assert!(fenced.overrides() > 0);
    // A blind goal seeker flown at a target just inside a corner, from a start heading
    // away from it, reaches it fenced.
    let corner = BEHIND.replace("targets = [{ x = -2.0, y = 0.0 }]", "targets = [{ x = -2.2, y = 2.2 }]");
    let sc2 = Scenario::from_toml_str(&corner).unwrap();
    let goal = trinav_core::GoalPlanner::new(Default::default()).unwrap();
    let mut fenced_goal = Geofence::new(GeofenceConfig::default(), rect(&sc2), goal).unwrap();
    assert_eq!(fly(&sc2, &mut fenced_goal).0, Termination::Success);
    // A planner that circles forever (0.5 m radius) near the centre is never overridden.
    let mut circling = Geofence::new(GeofenceConfig::default(), rect(&sc), ConstantPlanner(1.0)).unwrap();
    assert_eq!(fly(&sc, &mut circling).0, Termination::Timeout);
    assert_eq!(circling.overrides(), 0);
}

#[test]
fn away_from_the_edges_the_commands_are_the_inner_planners() {
    // MPC on the single-obstacle world stays well inside: bit-identical commands.
    let sc = Scenario::from_toml_str(
        r#"
name = "single"
workspace = { x_min = -2.5, x_max = 2.5, y_min = -2.5, y_max = 2.5 }
start = { x = 0.0, y = 0.0, yaw = 0.0 }
targets = [{ x = 2.0, y = 0.0 }]
obstacles = [{ shape = "cylinder", x = 1.0, y = 0.0, radius = 0.2 }]
"#,
    )
    .unwrap();
    let mpc = || trinav_planners::Mpc::new(trinav_planners::MpcConfig::default()).unwrap();
    let cfg = GeofenceConfig { margin_m: 0.1, ..GeofenceConfig::default() };
    let mut fenced = Geofence::new(cfg, rect(&sc), mpc()).unwrap();
    let mut plain = mpc();
    let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: false, seed: 0 };
    let mut sim = Sim::new(&sc, 0, &opts).unwrap();
    while sim.termination().is_none() {
        let input = sim.planner_input();
        let a = fenced.plan(&input);
        assert_eq!(a.to_bits(), plain.plan(&input).to_bits(), "step {}", sim.step_index());
        sim.step(a).unwrap();
    }
    assert_eq!(sim.termination(), Some(Termination::Success));
    assert_eq!(fenced.name(), "mpc+fence");
}

#[test]
fn bad_configs_are_refused_by_field() {
    let ws = Rect { x_min: -2.5, x_max: 2.5, y_min: -2.5, y_max: 2.5 };
    let e = |cfg: GeofenceConfig| Geofence::new(cfg, ws, ConstantPlanner(0.0)).unwrap_err().to_string();
    let d = GeofenceConfig::default();
    assert!(e(GeofenceConfig { margin_m: 2.5, ..d }).contains("geofence.margin_m"));
    assert!(e(GeofenceConfig { margin_m: -0.1, ..d }).contains("geofence.margin_m"));
    assert!(e(GeofenceConfig { lookahead_s: 0.0, ..d }).contains("geofence.lookahead_s"));
    assert!(e(GeofenceConfig { gain: 0.0, ..d }).contains("geofence.gain"));
    assert!(e(GeofenceConfig { yaw_lag_s: f64::NAN, ..d }).contains("geofence.yaw_lag_s"));
    assert!(e(GeofenceConfig { capture_m: 0.0, ..d }).contains("geofence.capture_m"));
}

#[test]
fn a_target_next_to_the_edge_is_still_reached_head_on() {
    // Target 0.3 m inside the +x edge, straight ahead: no turn after the approach would
    // stay inside the fence, but the approach reaches the target first.
    let s = BEHIND.replace("targets = [{ x = -2.0, y = 0.0 }]", "targets = [{ x = 2.2, y = 0.0 }]");
    let sc = Scenario::from_toml_str(&s).unwrap();
    let goal = trinav_core::GoalPlanner::new(Default::default()).unwrap();
    let mut fenced = Geofence::new(GeofenceConfig::default(), rect(&sc), goal).unwrap();
    let (term, _) = fly(&sc, &mut fenced);
    assert_eq!(term, Termination::Success);
    assert_eq!(fenced.overrides(), 0);
}

/// Three steps full left, three full right, and so on: the command keeps reversing before
/// the lagged yaw rate has caught up with it.
struct Zigzag;
impl Planner for Zigzag {
    fn name(&self) -> String {
        "zigzag".into()
    }
    fn plan(&mut self, input: &trinav_core::PlannerInput<'_>) -> f64 {
        if (input.step / 3).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        }
    }
}

#[test]
fn the_fence_keeps_its_margin_against_commands_the_yaw_rate_lags_behind() {
    // Starts 0.5-0.8 m from the +x edge, from which a turn still keeps the margin: every
    // inner planner is held at the fence's margin (0.15 m), not merely inside. The fence
    // predicts from the rate the lag leaves the vehicle with, not from its last command,
    // which after a reversal the vehicle is still far from.
    for (x, yaw) in [(1.8, 0.3), (1.7, -0.3), (2.0, 0.5), (1.5, 0.0)] {
        let sc = Scenario::from_toml_str(&format!(
            "name = \"edge\"\nworkspace = {{ x_min = -2.5, x_max = 2.5, y_min = -2.5, y_max = 2.5 }}\n\
             start = {{ x = {x}, y = 0.0, yaw = {yaw} }}\ntargets = [{{ x = -2.0, y = -2.0 }}]\n"
        ))
        .unwrap();
        let inner: [Box<dyn Planner>; 3] =
            [Box::new(ConstantPlanner(1.0)), Box::new(ConstantPlanner(-1.0)), Box::new(Zigzag)];
        for p in inner {
            let name = p.name();
            let mut fenced = Geofence::new(GeofenceConfig::default(), rect(&sc), p).unwrap();
            let (term, depth) = fly(&sc, &mut fenced);
            assert_ne!(term, Termination::Exit, "{name} from x {x}, yaw {yaw}");
            assert!(depth > 0.145, "{name} from x {x}, yaw {yaw}: came within {depth} m of the edge");
        }
    }
}

#[test]
fn heading_for_a_target_in_a_corner_the_fence_keeps_to_it_rather_than_turn_out() {
    // 0.65 m from a target 0.375 m inside both edges of a corner, heading straight at it:
    // no full turn keeps the margin any more, but flying on reaches the target inside. An
    // inner planner that turns away at full rate is overridden toward the target.
    let sc = Scenario::from_toml_str(
        "name = \"corner\"\nworkspace = { x_min = -2.5, x_max = 2.5, y_min = -2.5, y_max = 2.5 }\n\
         start = { x = 1.716, y = -1.6, yaw = -0.89 }\ntargets = [{ x = 2.125, y = -2.109 }]\n",
    )
    .unwrap();
    assert_eq!(fly(&sc, &mut ConstantPlanner(-1.0)).0, Termination::Exit, "alone it turns out");
    let mut fenced = Geofence::new(GeofenceConfig::default(), rect(&sc), ConstantPlanner(-1.0)).unwrap();
    assert_eq!(fly(&sc, &mut fenced).0, Termination::Success);
    assert!(fenced.overrides() > 0);
}
