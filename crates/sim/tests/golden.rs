//! Golden digest of a seeded run: any change to the simulator's numbers (dynamics, sensors,
//! noise stream, obstacle motion, suite generator) changes this digest. If a change is
//! intended, say so in the commit and update the constant to the printed value.

use trinav_core::{GoalPlanner, GoalPlannerConfig};
use trinav_sim::{run_episode_with, EpisodeOptions, Level, Sim, SimOptions, Suite, SuiteSize};

fn fnv(h: &mut u64, x: f64) {
    for b in x.to_bits().to_le_bytes() {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x100_0000_01b3);
    }
}

fn digest(dynamics: trinav_sim::DynamicsKind) -> (u64, usize) {
    let scenario = Suite::Dense.cell(SuiteSize::S20, Level::High, 1);
    let mut sim = Sim::new(&scenario, 0, &SimOptions { dynamics, sensor_noise: true, seed: 7 }).unwrap();
    let mut planner = GoalPlanner::new(GoalPlannerConfig::default()).unwrap();
    let ep = run_episode_with(&mut sim, &mut planner, &EpisodeOptions { record: true, time_planner: false })
        .unwrap();
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for r in &ep.records {
        for v in [r.t, r.x, r.y, r.z, r.yaw, r.u, r.r_cmd, r.r, r.energy_j] {
            fnv(&mut h, v);
        }
        for rg in &r.ranges {
            fnv(&mut h, rg.unwrap_or(-1.0));
        }
        for d in &r.dynamic {
            fnv(&mut h, d.x);
            fnv(&mut h, d.y);
        }
    }
    (h, ep.steps)
}

#[test]
fn kinematic_golden_digest() {
    let (h, steps) = digest(trinav_sim::DynamicsKind::Kinematic);
    assert_eq!((h, steps), (GOLDEN_KINEMATIC, GOLDEN_KINEMATIC_STEPS), "digest {h:#x} after {steps} steps");
}

const GOLDEN_KINEMATIC: u64 = 0x66c1_254a_7b98_8ea6;
const GOLDEN_KINEMATIC_STEPS: usize = 174;
