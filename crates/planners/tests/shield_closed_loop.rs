//! The shield in closed loop against commands that keep reversing before the lagged yaw
//! rate has caught up with them.

use trinav_core::{Planner, PlannerInput};
use trinav_planners::{Shield, ShieldConfig};
use trinav_sim::{run_episode, DynamicsKind, Scenario, Sim, SimOptions, Termination};

/// `period` steps full left, `period` full right, and so on.
struct Zigzag(usize);
impl Planner for Zigzag {
    fn name(&self) -> String {
        format!("zigzag every {} steps", self.0)
    }
    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        if (input.step / self.0).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        }
    }
}

#[test]
fn a_zigzagging_planner_is_kept_near_the_clearance_from_a_cylinder_ahead() {
    // The shield predicts from the yaw rate the lag leaves the vehicle with: after a
    // reversal the vehicle still turns the old way for a while, and a prediction from the
    // last command would think it already turns the new way.
    for (y, radius) in [(0.0, 0.2), (0.1, 0.2), (-0.15, 0.3), (0.2, 0.1), (0.05, 0.3)] {
        let sc = Scenario::from_toml_str(&format!(
            "name = \"cylinder\"\nworkspace = {{ x_min = -5.0, x_max = 5.0, y_min = -5.0, y_max = 5.0 }}\n\
             start = {{ x = 0.0, y = 0.0, yaw = 0.0 }}\ntargets = [{{ x = 3.0, y = 0.0 }}]\n\
             episode = {{ max_steps = 100 }}\n\
             obstacles = [{{ shape = \"cylinder\", x = 1.2, y = {y}, radius = {radius} }}]\n"
        ))
        .unwrap();
        for period in [2, 3, 4] {
            let mut shielded = Shield::new(ShieldConfig::default(), Zigzag(period)).unwrap();
            let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: false, seed: 0 };
            let mut sim = Sim::new(&sc, 0, &opts).unwrap();
            let ep = run_episode(&mut sim, &mut shielded).unwrap();
            let gap =
                ep.records.iter().map(|q| (q.x - 1.2).hypot(q.y - y) - radius).fold(f64::INFINITY, f64::min);
            let what = format!("{} at cylinder (1.2, {y}) r {radius}", Zigzag(period).name());
            assert_ne!(ep.termination, Termination::Collision, "{what}");
            // The clearance is 0.2 m from the returns (points on the surface).
            assert!(gap > 0.15, "{what}: came within {gap:.3} m of the surface");
        }
    }
}

/// The shield on its returns alone: no wall is taken as one, nor to go on.
fn points_only() -> ShieldConfig {
    ShieldConfig { fixed_wall_span_m: 0.0, fixed_wall_extend_m: 0.0, ..ShieldConfig::default() }
}

/// Flies `inner` behind a shield with `cfg` through `sc` with sensor noise on; returns the
/// termination and the shield's overrides.
fn fly<P: Planner>(sc: &Scenario, cfg: ShieldConfig, inner: P) -> (Termination, usize) {
    let mut shielded = Shield::new(cfg, inner).unwrap();
    let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: true, seed: 3 };
    let mut sim = Sim::new(sc, 0, &opts).unwrap();
    let ep = run_episode(&mut sim, &mut shielded).unwrap();
    (ep.termination, shielded.overrides())
}

/// Holds the heading.
struct Straight;
impl Planner for Straight {
    fn name(&self) -> String {
        "straight".into()
    }
    fn plan(&mut self, _: &PlannerInput<'_>) -> f64 {
        0.0
    }
}

#[test]
fn a_mover_head_on_still_grows_when_walls_are_known_fixed() {
    // A cylinder coming straight down the line at 0.3 m/s: its returns run along the front
    // beam, not across it, so the wall rule leaves them growing and the shield turns out
    // earlier than the fixed-return one does.
    let sc = Scenario::from_toml_str(
        "name = \"head-on\"\nworkspace = { x_min = -5.0, x_max = 8.0, y_min = -5.0, y_max = 5.0 }\n\
         start = { x = 0.0, y = 0.0, yaw = 0.0 }\ntargets = [{ x = 6.0, y = 0.0 }]\n\
         episode = { max_steps = 200 }\n\
         obstacles = [{ shape = \"cylinder\", x = 3.5, y = 0.0, radius = 0.2, \
         motion = { kind = \"linear\", to_x = -3.0, to_y = 0.0, speed = 0.3 } }]\n",
    )
    .unwrap();
    let moving = ShieldConfig { mover_speed_mps: 0.25, mover_cap_s: 2.0, ..points_only() };
    let walls = ShieldConfig { fixed_wall_span_m: 0.5, ..moving };
    let (_, grown) = fly(&sc, moving, Straight);
    let (_, kept) = fly(&sc, walls, Straight);
    assert!(grown > 0);
    assert_eq!(kept, grown, "the wall rule changed the shield's answer to a head-on mover");
}

/// Holds the heading for `.0` steps, then turns at `.1` rad/s.
struct TurnIn(usize, f64);
impl Planner for TurnIn {
    fn name(&self) -> String {
        format!("straight for {} steps, then {} rad/s", self.0, self.1)
    }
    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        if input.step < self.0 {
            0.0
        } else {
            self.1
        }
    }
}

#[test]
fn a_wall_swept_by_the_side_beam_is_kept_off_when_the_path_bends_into_it() {
    // Along a wall on the left, then a slow turn into it. The returns are points behind
    // the front beam's: turning at 0.2-0.3 rad/s the path meets the wall where no beam
    // has returned, and every escape from the returns alone stays open until it is too
    // late. Taken to go on 1 m past the side beam's newest return, the wall is kept off.
    for (wall_y, after, rate) in [(0.6, 20, 0.3), (0.45, 25, 0.2)] {
        let sc = Scenario::from_toml_str(&format!(
            "name = \"wall\"\nworkspace = {{ x_min = -2.0, x_max = 9.0, y_min = -4.0, y_max = 4.0 }}\n\
             start = {{ x = 0.0, y = 0.0, yaw = 0.0 }}\ntargets = [{{ x = 8.0, y = -3.0 }}]\n\
             episode = {{ max_steps = 80 }}\n\
             obstacles = [{{ shape = \"wall\", x1 = -1.0, y1 = {wall_y}, x2 = 7.0, y2 = {wall_y} }}]\n"
        ))
        .unwrap();
        let points = points_only();
        // The default: walls from 0.5 m runs, taken to go on 1 m.
        let extended = ShieldConfig::default();
        assert_eq!((extended.fixed_wall_span_m, extended.fixed_wall_extend_m), (0.5, 1.0));
        for seed in 0..3 {
            let gap = |cfg: ShieldConfig| {
                let mut shielded = Shield::new(cfg, TurnIn(after, rate)).unwrap();
                let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: true, seed };
                let mut sim = Sim::new(&sc, 0, &opts).unwrap();
                let ep = run_episode(&mut sim, &mut shielded).unwrap();
                let surface = wall_y - 0.05;
                let gap = ep.records.iter().map(|q| surface - q.y).fold(f64::INFINITY, f64::min);
                (ep.termination, gap)
            };
            let what = format!("wall at {wall_y}, {} (seed {seed})", TurnIn(after, rate).name());
            let (end, kept) = gap(extended);
            let (_, without) = gap(points);
            assert_ne!(end, Termination::Collision, "{what}");
            assert!(kept > 0.1 && kept > without, "{what}: {kept:.3} m from the wall, {without:.3} without");
        }
    }
}
