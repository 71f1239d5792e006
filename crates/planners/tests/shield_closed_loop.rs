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
