//! The oracle a planner is offered tells which obstacle each reading came from, the same
//! answer as `Sim::range_sources`, step by step.

use trinav_core::{Planner, PlannerInput};
use trinav_sim::{run_episode, Scenario, Sim, SimOptions};

/// One step's readings and what the oracle says they came from.
type Step = (Vec<Option<f64>>, Option<Vec<Option<usize>>>);

/// Records every step's readings and their sources as its oracle tells them.
struct Recorder(Vec<Step>);

impl Planner for Recorder {
    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        let sources = input.oracle.and_then(|w| w.range_sources()).map(<[_]>::to_vec);
        self.0.push((input.ranges.to_vec(), sources));
        0.0
    }
    fn name(&self) -> String {
        "recorder".into()
    }
}

#[test]
fn the_planners_oracle_names_the_obstacle_behind_each_reading() {
    // Flying straight along y = 0: the cylinder at (1.5, 0) (index 1) is ahead from the
    // start; the one at (0.5, 0.6) (index 0) passes the left beam; nothing on the right.
    let sc = Scenario::from_toml_str(
        "name = \"sources\"\nworkspace = { x_min = -3.0, x_max = 3.0, y_min = -3.0, y_max = 3.0 }\n\
         start = { x = 0.0, y = 0.0, yaw = 0.0 }\ntargets = [{ x = 2.5, y = 2.5 }]\n\
         episode = { max_steps = 12 }\n\
         obstacles = [{ shape = \"cylinder\", x = 0.5, y = 0.6, radius = 0.1 },\n\
                      { shape = \"cylinder\", x = 1.5, y = 0.0, radius = 0.2 }]\n",
    )
    .unwrap();
    let mut sim = Sim::new(&sc, 0, &SimOptions { sensor_noise: false, ..Default::default() }).unwrap();
    assert_eq!(sim.planner_input().oracle.and_then(|w| w.range_sources()), Some(sim.range_sources()));
    let mut rec = Recorder(Vec::new());
    run_episode(&mut sim, &mut rec).unwrap();
    assert_eq!(rec.0.len(), 12);
    let mut left_seen = false;
    for (step, (ranges, sources)) in rec.0.iter().enumerate() {
        let sources = sources.as_ref().expect("the simulator's oracle knows the sources");
        assert_eq!(sources.len(), ranges.len());
        for (r, s) in ranges.iter().zip(sources) {
            assert_eq!(r.is_some(), s.is_some(), "step {step}: a source for every return, none otherwise");
        }
        assert_eq!(sources[0], Some(1), "step {step}: the front beam returns from the cylinder ahead");
        assert_eq!(sources[2], None, "step {step}");
        left_seen |= sources[1] == Some(0);
    }
    assert!(left_seen, "the left beam returns from the cylinder it passes");
}
