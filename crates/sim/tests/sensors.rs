//! Range sensors against closed-form geometry, and the broad phase against brute force.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_PI_2;
use trinav_core::{Beam, Pose2, Vec2};
use trinav_sim::{ObstacleSpec, RangeSensor, RayCaster, SensorConfig, Workspace, World};

fn world(obs: &[ObstacleSpec]) -> World {
    World::new(Workspace::centred_square(20.0), obs)
}

fn read(w: &World, pose: Pose2, beams: Vec<Beam>, max_range: f64) -> Vec<Option<f64>> {
    let cfg = SensorConfig { beams, max_range, ..Default::default() };
    let s = RangeSensor::new(cfg, false);
    let mut out = Vec::new();
    s.read(w, &pose, &mut ChaCha8Rng::seed_from_u64(0), &mut out, &mut Vec::new());
    out
}

#[test]
fn front_left_right_closed_form() {
    // Cylinder r = 0.5 at (2, 0): front 1.5. Wall x in [-1, 1] at y = 3 (thickness 0.2): left 2.9.
    let w = world(&[
        ObstacleSpec::cylinder(2.0, 0.0, 0.5),
        ObstacleSpec::wall(Vec2::new(-1.0, 3.0), Vec2::new(1.0, 3.0), 0.2),
    ]);
    let r = read(&w, Pose2::new(0.0, 0.0, 0.0), Beam::default_three(), 4.0);
    assert!((r[0].unwrap() - 1.5).abs() < 1e-12);
    assert!((r[1].unwrap() - 2.9).abs() < 1e-12);
    assert_eq!(r[2], None, "nothing on the right within range");
    // Rotated vehicle: facing +y, the front beam now sees the wall, the right beam the cylinder.
    let r = read(&w, Pose2::new(0.0, 0.0, FRAC_PI_2), Beam::default_three(), 4.0);
    assert!((r[0].unwrap() - 2.9).abs() < 1e-12);
    assert!((r[2].unwrap() - 1.5).abs() < 1e-12);
    assert_eq!(r[1], None);
}

#[test]
fn tangent_ray_hits_at_tangent_point() {
    // Ray along y = 0.5 grazes the cylinder r = 0.5 at (2, 0): contact at x = 2.
    let w = world(&[ObstacleSpec::cylinder(2.0, 0.0, 0.5)]);
    let r = read(&w, Pose2::new(0.0, 0.5, 0.0), vec![Beam::at(0.0)], 4.0);
    assert!((r[0].unwrap() - 2.0).abs() < 1e-6, "{r:?}");
    // Just outside the tangent: no return.
    let r = read(&w, Pose2::new(0.0, 0.5 + 1e-9, 0.0), vec![Beam::at(0.0)], 4.0);
    assert_eq!(r[0], None);
}

#[test]
fn hit_exactly_at_max_range_is_returned() {
    let w = world(&[ObstacleSpec::cylinder(4.5, 0.0, 0.5)]);
    let r = read(&w, Pose2::new(0.0, 0.0, 0.0), vec![Beam::at(0.0)], 4.0);
    assert_eq!(r[0], Some(4.0));
    // A hair beyond: no return.
    let w = world(&[ObstacleSpec::cylinder(4.5 + 1e-9, 0.0, 0.5)]);
    let r = read(&w, Pose2::new(0.0, 0.0, 0.0), vec![Beam::at(0.0)], 4.0);
    assert_eq!(r[0], None);
}

#[test]
fn obstacle_behind_the_sensor_is_not_seen() {
    let w = world(&[
        ObstacleSpec::cylinder(-2.0, 0.0, 0.5),
        ObstacleSpec::wall(Vec2::new(-3.0, -1.0), Vec2::new(-3.0, 1.0), 0.1),
    ]);
    let r = read(&w, Pose2::new(0.0, 0.0, 0.0), vec![Beam::at(0.0)], 4.0);
    assert_eq!(r[0], None);
    let r = read(&w, Pose2::new(0.0, 0.0, 0.0), vec![Beam::at(std::f64::consts::PI)], 4.0);
    assert!((r[0].unwrap() - 1.5).abs() < 1e-12);
}

#[test]
fn sensor_inside_an_obstacle_reads_zero() {
    let w = world(&[
        ObstacleSpec::cylinder(0.0, 0.0, 0.5),
        ObstacleSpec::wall(Vec2::new(5.0, -1.0), Vec2::new(5.0, 1.0), 0.4),
    ]);
    let r = read(&w, Pose2::new(0.1, 0.1, 0.3), Beam::default_three(), 4.0);
    assert_eq!(r, vec![Some(0.0); 3]);
    let r = read(&w, Pose2::new(5.1, 0.0, 0.0), vec![Beam::at(0.0)], 4.0);
    assert_eq!(r[0], Some(0.0));
}

#[test]
fn mount_offset_moves_the_origin() {
    // Beam mounted 0.1 m forward and 0.05 m left, pointing forward.
    let w = world(&[ObstacleSpec::wall(Vec2::new(2.0, -3.0), Vec2::new(2.0, 3.0), 0.0)]);
    let b = Beam { angle: 0.0, mount_x: 0.1, mount_y: 0.05 };
    let r = read(&w, Pose2::new(0.0, 0.0, 0.0), vec![b], 4.0);
    assert!((r[0].unwrap() - 1.9).abs() < 1e-12);
    // Oblique beam at 45 deg from the same mount: 1.9 / cos 45.
    let b = Beam { angle: std::f64::consts::FRAC_PI_4, ..b };
    let r = read(&w, Pose2::new(0.0, 0.0, 0.0), vec![b], 4.0);
    assert!((r[0].unwrap() - 1.9 * 2f64.sqrt()).abs() < 1e-12);
}

#[test]
fn noise_is_seeded_and_dropouts_are_no_returns() {
    let w = world(&[ObstacleSpec::cylinder(2.0, 0.0, 0.5)]);
    let cfg = SensorConfig { range_noise_std: 0.05, ..Default::default() };
    let s = RangeSensor::new(cfg.clone(), true);
    let pose = Pose2::new(0.0, 0.0, 0.0);
    let sample = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut v = Vec::new();
        let mut out = Vec::new();
        for _ in 0..2000 {
            s.read(&w, &pose, &mut rng, &mut out, &mut Vec::new());
            v.push(out[0].unwrap());
        }
        v
    };
    let a = sample(1);
    assert_eq!(a, sample(1));
    assert_ne!(a, sample(2));
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    let sd = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
    assert!((mean - 1.5).abs() < 0.005 && (sd - 0.05).abs() < 0.005, "mean {mean} sd {sd}");
    let s = RangeSensor::new(SensorConfig { dropout_prob: 1.0, ..cfg }, true);
    let mut out = Vec::new();
    s.read(&w, &pose, &mut ChaCha8Rng::seed_from_u64(0), &mut out, &mut Vec::new());
    assert_eq!(out, vec![None; 3]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The grid broad phase gives exactly the brute-force answer.
    #[test]
    fn broadphase_matches_brute_force(seed in 0u64..10_000, n in 1usize..200) {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut obs = Vec::new();
        for i in 0..n {
            let x = rng.random_range(-12.0..12.0);
            let y = rng.random_range(-12.0..12.0);
            if i % 5 == 4 {
                let a = rng.random_range(0.0..6.3);
                let l = rng.random_range(0.0..3.0);
                obs.push(ObstacleSpec::wall(Vec2::new(x, y), Vec2::new(x + l * f64::cos(a), y + l * f64::sin(a)), rng.random_range(0.0..0.3)));
            } else if i % 3 == 0 {
                obs.push(ObstacleSpec::linear(x, y, 0.2, Vec2::new(x + 1.0, y - 0.5), 0.25, 0.3));
            } else {
                obs.push(ObstacleSpec::cylinder(x, y, rng.random_range(0.05..0.6)));
            }
        }
        let mut fast = world(&obs);
        let mut slow = world(&obs);
        slow.set_broadphase(false);
        for k in 0..50 {
            let t = k as f64 * 0.7;
            fast.set_time(t);
            slow.set_time(t);
            let o = Vec2::new(rng.random_range(-14.0..14.0), rng.random_range(-14.0..14.0));
            let d = Vec2::from_angle(rng.random_range(-3.2..3.2));
            let m = rng.random_range(0.1..8.0);
            prop_assert_eq!(fast.cast(o, d, m), slow.cast(o, d, m));
            let rr = rng.random_range(0.0..0.5);
            prop_assert_eq!(fast.disc_contact(o, rr), slow.disc_contact(o, rr));
        }
        // Axis-aligned rays exercise the zero-direction branches.
        for d in [Vec2::new(1.0, 0.0), Vec2::new(-1.0, 0.0), Vec2::new(0.0, 1.0), Vec2::new(0.0, -1.0)] {
            let o = Vec2::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0));
            prop_assert_eq!(fast.cast(o, d, 6.0), slow.cast(o, d, 6.0));
        }
    }
}
