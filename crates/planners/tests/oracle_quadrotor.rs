//! The oracle plans with a kinematic model; flown on the quadrotor model (whose
//! translational response lags that model) it must still capture the 0.1 m target disc
//! rather than orbit it: it aims at the disc's centre, not its edge.

use trinav_planners::{Oracle, OracleConfig};
use trinav_sim::{run_episode, DynamicsKind, Level, Sim, SimOptions, Suite, SuiteSize, Termination};

#[test]
fn oracle_captures_targets_on_the_quadrotor_model() {
    let sc = Suite::Dense.cell(SuiteSize::S20, Level::None, 0);
    let opts = SimOptions { dynamics: DynamicsKind::Quadrotor, sensor_noise: false, seed: 1 };
    for target in 0..4 {
        let mut sim = Sim::new(&sc, target, &opts).unwrap();
        let mut oracle = Oracle::new(OracleConfig::default()).unwrap();
        let s = run_episode(&mut sim, &mut oracle).unwrap();
        assert_eq!(
            s.termination,
            Termination::Success,
            "target {target}: {:?} after {} steps",
            s.termination,
            s.steps
        );
        // A direct flight to a target 8.5-12 m away takes 170-240 steps; an orbit adds more.
        assert!(s.steps < 300, "target {target}: {} steps", s.steps);
    }
}
