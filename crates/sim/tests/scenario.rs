//! Scenario files: round trip, defaults, and errors that name the field.

use proptest::prelude::*;
use trinav_sim::{training_world, Level, Scenario, ScenarioError, Suite, SuiteSize};

const GOOD: &str = r#"
name = "demo"

[workspace]
x_min = -5.0
x_max = 5.0
y_min = -5.0
y_max = 5.0

[start]
x = 0.0
y = 0.0

[[targets]]
x = 4.0
y = 0.0

[[obstacles]]
shape = "cylinder"
x = 2.0
y = 0.0

[[obstacles]]
shape = "cylinder"
x = 1.0
y = 2.0
radius = 0.3
motion = { kind = "linear", to_x = 1.0, to_y = -2.0, speed = 0.25 }

[[obstacles]]
shape = "wall"
x1 = -3.0
y1 = -3.0
x2 = -3.0
y2 = 3.0
thickness = 0.2

[[obstacles]]
shape = "cylinder"
x = -1.0
y = 2.0
[obstacles.motion]
kind = "pendulum"
angle = 0.0
amplitude = 0.8

[sensors]
max_range = 3.0
"#;

fn field_of(src: &str) -> String {
    match Scenario::from_toml_str(src) {
        Ok(_) => panic!("accepted: {src}"),
        Err(e) => {
            let f = e.field().unwrap_or("").to_string();
            // The message names the field as well.
            assert!(e.to_string().contains(&f), "{e}");
            f
        }
    }
}

#[test]
fn parses_with_defaults_and_round_trips() {
    let sc = Scenario::from_toml_str(GOOD).unwrap();
    assert_eq!(sc.obstacles.len(), 4);
    assert_eq!(sc.obstacles[0].radius(), 0.2);
    assert_eq!(sc.targets[0].radius, 0.1);
    assert_eq!(sc.vehicle.body_radius, 0.07);
    assert_eq!(sc.episode.max_steps, 512);
    assert_eq!(sc.sensors.beams.len(), 3);
    assert_eq!(sc.sensors.max_range, 3.0);
    let back = Scenario::from_toml_str(&sc.to_toml_string()).unwrap();
    assert_eq!(sc, back);
}

#[test]
fn unknown_key_names_the_field() {
    let src = GOOD.replace("radius = 0.3", "radius = 0.3\nradiuss = 1.0");
    let f = field_of(&src);
    assert!(f.contains("radiuss"), "{f}");
    assert!(f.starts_with("obstacles[1]"), "{f}");
    let f = field_of(&GOOD.replace("max_range = 3.0", "max_rang = 3.0"));
    assert_eq!(f, "sensors.max_rang");
    let f = field_of(&format!("colour = 1\n{GOOD}"));
    assert_eq!(f, "colour");
}

#[test]
fn negative_radius_names_the_field() {
    let f = field_of(&GOOD.replace("radius = 0.3", "radius = -0.3"));
    assert_eq!(f, "obstacles[1].radius");
}

#[test]
fn start_inside_an_obstacle_is_rejected() {
    let f = field_of(&GOOD.replace("x = 2.0\ny = 0.0", "x = 0.1\ny = 0.0"));
    assert_eq!(f, "start");
}

#[test]
fn target_outside_the_workspace_is_rejected() {
    let f = field_of(&GOOD.replace("[[targets]]\nx = 4.0", "[[targets]]\nx = 6.0"));
    assert_eq!(f, "targets[0]");
}

#[test]
fn malformed_files_are_errors_not_panics() {
    for src in [
        "",
        "workspace = 3",
        "[workspace]\nx_min = \"a\"",
        GOOD.split("[[targets]]").next().unwrap(),
        "[[[",
        "name = 1",
    ] {
        assert!(matches!(
            Scenario::from_toml_str(src),
            Err(ScenarioError::Parse { .. } | ScenarioError::Syntax { .. } | ScenarioError::Invalid(_))
        ));
    }
    let f = field_of(&GOOD.replace("kind = \"pendulum\"", "kind = \"orbit\""));
    assert!(f.contains("obstacles[3].motion"), "{f}");
    let f = field_of(&GOOD.replace("max_range = 3.0", "max_range = -3.0"));
    assert_eq!(f, "sensors.max_range");
}

#[test]
fn suite_cells_round_trip_through_toml() {
    for size in SuiteSize::ALL {
        let sc = Suite::Dense.cell(size, Level::High, 11);
        assert_eq!(Scenario::from_toml_str(&sc.to_toml_string()).unwrap(), sc);
    }
    let tw = training_world(1);
    assert_eq!(Scenario::from_toml_str(&tw.to_toml_string()).unwrap(), tw);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// No generated layout puts an obstacle (anywhere on its movement range) on the start
    /// or on a target, and every layout is a valid scenario.
    #[test]
    fn suite_never_blocks_start_or_targets(seed in any::<u64>(), big in any::<bool>(), lv in 0usize..4) {
        let size = if big { SuiteSize::S20 } else { SuiteSize::S5 };
        let sc = Suite::Dense.cell(size, Level::ALL[lv], seed);
        prop_assert!(sc.validate().is_ok());
        let br = sc.vehicle.body_radius;
        let start = trinav_core::Vec2::new(sc.start.x, sc.start.y);
        for o in &sc.obstacles {
            let swept = trinav_core::Shape::Segment(o.swept());
            prop_assert!(swept.surface_distance(start) > br + 0.1);
            for t in &sc.targets {
                prop_assert!(swept.surface_distance(t.position()) > br + t.radius);
            }
        }
        let (ns, nd) = Level::ALL[lv].counts(size);
        prop_assert_eq!(sc.obstacles.len(), ns + nd);
    }
}

#[test]
fn documented_example_parses() {
    let doc = include_str!("../../../docs/scenario-format.md");
    let start = doc.find("```toml\n").unwrap() + 8;
    let end = start + doc[start..].find("```").unwrap();
    let sc = Scenario::from_toml_str(&doc[start..end]).unwrap();
    assert_eq!(sc.obstacles.len(), 4);
    assert_eq!(sc.sensors.beams[0].mount_x, 0.03);
}

/// Regression: a string where an obstacle's number belongs was reported as `targets[0]`
/// (or with an empty field); an internally tagged table's span covers the whole array.
#[test]
fn a_bad_obstacle_value_names_the_obstacle_key() {
    let f = field_of(&GOOD.replace("x = -1.0\ny = 2.0", "x = -1.0\ny = \"two\""));
    assert_eq!(f, "obstacles[3].y");
    let inline = "workspace = { x_min = -5.0, x_max = 5.0, y_min = -5.0, y_max = 5.0 }\n\
                  start = { x = 0.0, y = 0.0 }\ntargets = [{ x = 4.0, y = 0.0 }]\n\
                  obstacles = [{ shape = \"cylinder\", x = 1.0, y = 1.0 }, \
                  { shape = \"cylinder\", x = 1.0, y = false }]\n";
    assert_eq!(field_of(inline), "obstacles[1].y");
}

/// Regression: a missing `workspace` was reported as `name`.
#[test]
fn a_missing_table_is_named() {
    let src = "name = \"w\"\nstart = { x = 0.0, y = 0.0 }\ntargets = [{ x = 4.0, y = 0.0 }]\n";
    assert_eq!(field_of(src), "workspace");
    let src = "workspace = { x_min = -5.0, x_max = 5.0, y_min = -5.0 }\n";
    assert_eq!(field_of(src), "workspace.y_max");
}

#[test]
fn syntax_errors_carry_line_and_column() {
    let src = "name = \"w\"\nstart = { x = 0.0, y = 0.0\ntargets = []\n";
    match Scenario::from_toml_str(src) {
        Err(e @ ScenarioError::Syntax { .. }) => {
            let ScenarioError::Syntax { line, column, .. } = e else { unreachable!() };
            assert_eq!((line, column), (2, 27), "{e}");
            assert!(e.to_string().contains("line 2, column 27"), "{e}");
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

/// Regression: an amplitude of 5e-324 passed (> 0) and the obstacle's position was NaN.
#[test]
fn a_vanishing_pendulum_amplitude_is_rejected_with_its_range() {
    let src = GOOD.replace("amplitude = 0.8", "amplitude = 5e-324");
    let e = Scenario::from_toml_str(&src).unwrap_err();
    assert_eq!(e.field(), Some("obstacles[3].motion.amplitude"));
    assert!(e.to_string().contains("[0.001, 100]"), "{e}");
    let ok = Scenario::from_toml_str(&GOOD.replace("amplitude = 0.8", "amplitude = 0.001")).unwrap();
    assert!(ok.obstacles[3].position_at(1.3).x.is_finite());
}
