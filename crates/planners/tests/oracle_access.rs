//! Only the oracle may read `PlannerInput::oracle`: the sparse planners must give
//! bit-identical commands with and without it; the oracle must react to it.

use trinav_core::{Beam, Circle, Planner, PlannerInput, Pose2, Shape, Vec2, WorldOracle};
use trinav_planners::{
    Apf, ApfConfig, Dwa, DwaConfig, Mpc, MpcConfig, Oracle, OracleConfig, SShape, SShapeConfig, TrackSearch,
};

struct Static(Vec<Shape>);
impl WorldOracle for Static {
    fn shapes_at(&self, _t: f64, out: &mut Vec<Shape>) {
        out.extend_from_slice(&self.0);
    }
}

/// A fixed sequence of poses and readings (open loop), as a planner would see them.
fn inputs() -> Vec<(f64, Pose2, [Option<f64>; 3])> {
    (0..40)
        .map(|k| {
            let t = k as f64 * 0.1;
            let pose =
                Pose2::new(0.05 * k as f64, 0.02 * (k as f64 * 0.3).sin(), 0.1 * (k as f64 * 0.2).sin());
            let front = if k < 15 { Some(0.8 - 0.05 * k as f64) } else { None };
            let left = if (10..25).contains(&k) { Some(0.4) } else { None };
            (t, pose, [front, left, None])
        })
        .collect()
}

fn commands(p: &mut dyn Planner, world: Option<&dyn WorldOracle>) -> Vec<f64> {
    let beams = Beam::default_three();
    p.reset();
    inputs()
        .iter()
        .enumerate()
        .map(|(step, (t, pose, ranges))| {
            let input = PlannerInput {
                t: *t,
                step,
                pose: *pose,
                ranges,
                beams: &beams,
                max_range: 4.0,
                target: Vec2::new(2.0, 0.0),
                speed: 0.5,
                r_min: -1.0,
                r_max: 1.0,
                dt: 0.1,
                oracle: world,
            };
            p.plan(&input)
        })
        .collect()
}

fn world() -> Static {
    // Deliberately different from what the readings suggest.
    Static(vec![
        Shape::Circle(Circle { c: Vec2::new(0.5, 0.3), r: 0.3 }),
        Shape::Circle(Circle { c: Vec2::new(1.5, -0.2), r: 0.2 }),
    ])
}

#[test]
fn sparse_planners_ignore_the_oracle() {
    let w = world();
    let mut planners: Vec<Box<dyn Planner>> = vec![
        Box::new(Mpc::new(MpcConfig::default()).unwrap()),
        Box::new(Dwa::new(DwaConfig::default()).unwrap()),
        Box::new(Apf::new(ApfConfig::default()).unwrap()),
        Box::new(SShape::new(SShapeConfig::default(), Mpc::new(MpcConfig::default()).unwrap()).unwrap()),
        Box::new(TrackSearch::new(Default::default()).unwrap()),
    ];
    for p in planners.iter_mut() {
        let without = commands(p.as_mut(), None);
        let with = commands(p.as_mut(), Some(&w));
        assert_eq!(without, with, "{} reads the oracle", p.name());
        assert!(without.iter().all(|r| r.is_finite() && (-1.0..=1.0).contains(r)));
        // And they do react to the readings at all (not a constant).
        assert!(without.iter().any(|r| r.abs() > 0.2), "{}: {without:?}", p.name());
    }
}

#[test]
fn oracle_uses_the_world() {
    let w = world();
    let mut p = Oracle::new(OracleConfig::default()).unwrap();
    let without = commands(&mut p, None);
    let with = commands(&mut p, Some(&w));
    assert_ne!(without, with);
    // Without an oracle it sees no obstacles: a vehicle facing the target goes straight.
    assert!(without[0].abs() < 0.25, "{without:?}");
}

#[test]
fn planners_are_deterministic_across_resets() {
    let w = world();
    let mut planners: Vec<Box<dyn Planner>> = vec![
        Box::new(Mpc::new(MpcConfig::default()).unwrap()),
        Box::new(Dwa::new(DwaConfig::default()).unwrap()),
        Box::new(Apf::new(ApfConfig::default()).unwrap()),
        Box::new(Oracle::new(OracleConfig::default()).unwrap()),
        Box::new(TrackSearch::new(Default::default()).unwrap()),
    ];
    for p in planners.iter_mut() {
        let a = commands(p.as_mut(), Some(&w));
        let b = commands(p.as_mut(), Some(&w));
        assert_eq!(a, b, "{} keeps state across reset", p.name());
    }
}
