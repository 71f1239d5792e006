//! The paper's real-world arena (1.63 x 2.0 m, Section "Real-World Experimental Results")
//! as a room with walls, and random layouts in it for training a policy for real flights.
//! The shipped scenario files `scenarios/lab/*.toml` are four fixed layouts of this room.

use crate::obstacle::{Motion, ObstacleSpec};
use crate::scenario::{EpisodeConfig, Scenario, StartPose, Target};
use crate::workspace::Workspace;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trinav_core::Vec2;

/// Length of the room along x (m).
pub const LAB_LENGTH_M: f64 = 2.0;
/// Width of the room along y (m).
pub const LAB_WIDTH_M: f64 = 1.63;
/// Wall thickness (m); the inner faces are the workspace edges.
pub const LAB_WALL_M: f64 = 0.1;
/// Forward speed in the room (m/s): slower than the suite's 0.5 m/s, since at 0.5 m/s a
/// wall coming into view leaves little room for the turn.
pub const LAB_SPEED_M_S: f64 = 0.3;
/// Radius of the lab's obstacles (m).
pub const LAB_OBSTACLE_RADIUS_M: f64 = 0.1;

/// The empty room: workspace `[0, 2] x [-0.815, 0.815]`, four walls outside its edges,
/// start at (0.3, 0) facing +x, one target at the far end, 30 s episodes.
pub fn lab_room(name: &str) -> Scenario {
    let h = LAB_WIDTH_M / 2.0;
    let ws = Workspace { x_min: 0.0, x_max: LAB_LENGTH_M, y_min: -h, y_max: h };
    let mut sc = Scenario::empty(
        name,
        ws,
        StartPose { x: 0.3, y: 0.0, yaw: 0.0 },
        Target { x: 1.6, y: 0.0, radius: 0.15 },
    );
    let t = LAB_WALL_M / 2.0;
    let (x0, x1, y0, y1) = (-t, LAB_LENGTH_M + t, -h - t, h + t);
    for (a, b) in [((x0, y0), (x0, y1)), ((x1, y0), (x1, y1)), ((x0, y0), (x1, y0)), ((x0, y1), (x1, y1))] {
        sc.obstacles.push(ObstacleSpec::wall(Vec2::new(a.0, a.1), Vec2::new(b.0, b.1), LAB_WALL_M));
    }
    sc.vehicle.speed = LAB_SPEED_M_S;
    sc.episode = EpisodeConfig { max_steps: 300 };
    sc
}

/// A random layout of the room from `seed`: start near one end (random offset and
/// heading), a target near the other, and one of the paper's four situations: no obstacle
/// (20 %), one static cylinder between them (30 %), four static cylinders (30 %), or one
/// pendulum swinging across the room (20 %).
pub fn lab_world(seed: u64) -> Scenario {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sc = lab_room(&format!("lab-random-{seed}"));
    let start = Vec2::new(rng.random_range(0.2..0.5), rng.random_range(-0.4..0.4));
    sc.start = StartPose { x: start.x, y: start.y, yaw: rng.random_range(-0.6..0.6) };
    let target = Vec2::new(rng.random_range(1.4..1.8), rng.random_range(-0.55..0.55));
    sc.targets = vec![Target { x: target.x, y: target.y, radius: 0.15 }];
    let r = LAB_OBSTACLE_RADIUS_M;
    let kind: f64 = rng.random();
    let statics = if kind < 0.2 {
        0
    } else if kind < 0.5 {
        1
    } else if kind < 0.8 {
        4
    } else {
        let amplitude = rng.random_range(0.2..0.4);
        sc.obstacles.push(ObstacleSpec::Cylinder {
            x: rng.random_range(0.8..1.2),
            y: rng.random_range(-0.2..0.2),
            radius: r,
            motion: Some(Motion::Pendulum {
                angle: std::f64::consts::FRAC_PI_2,
                amplitude,
                speed: rng.random_range(0.15..0.35),
                phase: rng.random_range(0.0..1.0),
            }),
        });
        0
    };
    let mut placed: Vec<Vec2> = Vec::new();
    let mut tries = 0;
    while placed.len() < statics && tries < 1000 {
        tries += 1;
        let p = if statics == 1 {
            // Between start and target, near the line, as in the paper's episodes.
            let f = rng.random_range(0.35..0.65);
            let on = start + (target - start) * f;
            Vec2::new(on.x, on.y + rng.random_range(-0.2..0.2))
        } else {
            Vec2::new(rng.random_range(0.7..1.45), rng.random_range(-0.65..0.65))
        };
        let clear = (p - start).norm() > 0.4
            && (p - target).norm() > 0.35
            && placed.iter().all(|q| (p - *q).norm() > 0.45);
        if clear {
            placed.push(p);
        }
    }
    for p in placed {
        sc.obstacles.push(ObstacleSpec::Cylinder { x: p.x, y: p.y, radius: r, motion: None });
    }
    sc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_rooms_are_valid_seeded_and_walled() {
        let mut counts = [0usize; 3];
        for seed in 0..200 {
            let sc = lab_world(seed);
            sc.validate().unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            assert_eq!(sc, lab_world(seed));
            let walls = sc.obstacles.iter().filter(|o| matches!(o, ObstacleSpec::Wall { .. })).count();
            assert_eq!(walls, 4);
            let cyl = sc.obstacles.len() - walls;
            counts[cyl.min(2)] += 1;
            assert!(sc.workspace.contains(sc.start.pose().position()));
            assert!(sc.workspace.contains(sc.targets[0].position()));
        }
        assert!(counts.iter().all(|&c| c > 10), "{counts:?}");
    }

    #[test]
    fn the_room_matches_the_lab_scenario_files() {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/lab/empty.toml");
        let lab = Scenario::load(&file).unwrap();
        let room = lab_room("x");
        assert_eq!(lab.workspace, room.workspace);
        assert_eq!(lab.vehicle.speed, room.vehicle.speed);
        assert_eq!(lab.obstacles, room.obstacles, "the files' walls are the room's");
    }

    #[test]
    fn the_pendulum_phase_files_are_the_pendulum_scenario_at_eighths_of_its_swing() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let base = Scenario::load(&dir.join("lab/pendulum.toml")).unwrap();
        for i in 0..8 {
            let mut sc = Scenario::load(&dir.join(format!("lab-pendulum-phases/phase{i}.toml"))).unwrap();
            assert_eq!(sc.name, format!("lab-pendulum-phase{i}"));
            let pendulum = sc.obstacles.iter_mut().find(|o| o.is_dynamic()).unwrap();
            let ObstacleSpec::Cylinder { motion: Some(Motion::Pendulum { phase, .. }), .. } = pendulum else {
                panic!("phase{i}: the moving obstacle is the pendulum")
            };
            assert_eq!(*phase, i as f64 / 8.0);
            *phase = 0.0;
            sc.name = base.name.clone();
            assert_eq!(sc, base, "phase{i} differs from lab/pendulum.toml in more than the phase");
        }
    }
}
