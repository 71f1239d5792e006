//! Which obstacle a collision was with, and how much warning the beams gave
//! (`EpisodeSummary::contact`).

use trinav_core::{GoalPlanner, Planner};
use trinav_sim::{run_episode, DynamicsKind, ObstacleKind, Scenario, Sim, SimOptions, Termination};

const BASE: &str = r#"
workspace = { x_min = -2.5, x_max = 2.5, y_min = -2.5, y_max = 2.5 }
start = { x = 0.0, y = 0.0, yaw = 0.0 }
targets = [{ x = 2.0, y = 0.0 }]
"#;

fn fly(obstacles: &str) -> trinav_sim::EpisodeSummary {
    let sc = Scenario::from_toml_str(&format!("{BASE}{obstacles}")).unwrap();
    let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: false, seed: 0 };
    let mut sim = Sim::new(&sc, 0, &opts).unwrap();
    let mut goal = GoalPlanner::new(Default::default()).unwrap();
    goal.reset();
    run_episode(&mut sim, &mut goal).unwrap()
}

#[test]
fn a_cylinder_ahead_is_hit_head_on_after_a_long_warning() {
    // The second cylinder is off the path: never the collider.
    let ep = fly(r#"obstacles = [{ shape = "cylinder", x = 0.0, y = 2.0, radius = 0.2 },
                        { shape = "cylinder", x = 1.0, y = 0.0, radius = 0.2 }]"#);
    assert_eq!(ep.termination, Termination::Collision);
    let c = ep.contact.expect("a collision has a contact");
    assert_eq!((c.obstacle, c.kind), (1, ObstacleKind::Static));
    assert!(c.bearing.abs() < 0.05, "bearing {}", c.bearing);
    // The front beam returned from it at the first step (0.8 m away, 4 m range): the
    // warning is the whole flight, 0.73 m at 0.05 m per step.
    let w = c.warning_steps.expect("the front beam saw it");
    assert_eq!(w, ep.steps);
    assert!((14..=16).contains(&w), "{w}");
}

#[test]
fn a_cylinder_in_the_blind_band_gives_almost_no_warning() {
    // Centre 0.25 m left of the path: the front ray (y = 0) misses a 0.2 m cylinder, the
    // 0.07 m body disc does not. Only the left beam sees it, once it is beside it.
    let ep = fly(r#"obstacles = [{ shape = "cylinder", x = 1.0, y = 0.25, radius = 0.2 }]"#);
    assert_eq!(ep.termination, Termination::Collision);
    let c = ep.contact.unwrap();
    assert_eq!(c.kind, ObstacleKind::Static);
    assert!(c.bearing > 0.5 && c.bearing < 1.6, "to the left: {}", c.bearing);
    let w = c.warning_steps.expect("the left beam catches it in passing");
    assert!(w <= 3, "{w}");
}

#[test]
fn a_crossing_cylinder_is_a_moving_collider() {
    // Comes up from the right at 1 m/s and reaches the path at x = 1 when the vehicle does.
    let ep = fly(
        r#"obstacles = [{ shape = "cylinder", x = 1.0, y = -2.0, radius = 0.2, motion = { kind = "linear", to_x = 1.0, to_y = 2.0, speed = 1.0 } }]"#,
    );
    assert_eq!(ep.termination, Termination::Collision);
    let c = ep.contact.unwrap();
    assert_eq!(c.kind, ObstacleKind::Moving);
    assert!(c.bearing < 0.0, "from the right: {}", c.bearing);
}

#[test]
fn no_collision_no_contact() {
    let ep = fly(r#"obstacles = [{ shape = "cylinder", x = 1.0, y = 1.0, radius = 0.2 }]"#);
    assert_eq!(ep.termination, Termination::Success);
    assert!(ep.contact.is_none());
}

#[test]
fn a_wall_across_the_path_warns_from_the_first_step() {
    let ep = fly(r#"obstacles = [{ shape = "wall", x1 = 1.0, y1 = -1.0, x2 = 1.0, y2 = 1.0 }]"#);
    assert_eq!(ep.termination, Termination::Collision);
    let c = ep.contact.unwrap();
    assert_eq!(c.kind, ObstacleKind::Wall);
    assert_eq!(c.warning_steps, Some(ep.steps));
}

#[test]
fn a_wall_seen_far_from_where_it_is_hit_gives_little_warning() {
    // A diagonal wall whose end sits just left of the path at x = 1 (its 0.1 m thickness clear of y = 0): the front beam
    // (y = 0) passes the end, the left beam returns the wall from the first step, 1 m from
    // the end, and its returns reach the end's neighbourhood only in the last few steps.
    let ep = fly(r#"obstacles = [{ shape = "wall", x1 = 1.0, y1 = 0.09, x2 = -0.5, y2 = 1.5 }]"#);
    assert_eq!(ep.termination, Termination::Collision);
    let c = ep.contact.unwrap();
    assert_eq!(c.kind, ObstacleKind::Wall);
    let w = c.warning_steps.expect("the left beam's returns reach the end before contact");
    assert!(ep.steps >= 15 && w <= 5, "warning {w} of {} steps", ep.steps);
}
