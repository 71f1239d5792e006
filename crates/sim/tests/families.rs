//! The world families (docs/families.md): every cell of every family gives valid, feasible
//! worlds (start and targets clear, every target reachable), deterministic in the seed,
//! with the counts and ranges its rules state.

use proptest::prelude::*;
use trinav_core::Vec2;
use trinav_sim::family::{is_feasible, ArenaRules, ForestRules, TrafficRules, WallsRules};
use trinav_sim::reach::{unreachable_targets, REACH_MARGIN_M};
use trinav_sim::{FamilyRules, Level, Motion, ObstacleSpec, Scenario, Suite, SuiteDescription, SuiteSize};

const FAMILIES: [Suite; 5] = [Suite::Forest, Suite::Walls, Suite::Arena, Suite::Traffic, Suite::Mixed];

fn walls(sc: &Scenario) -> usize {
    sc.obstacles.iter().filter(|o| matches!(o, ObstacleSpec::Wall { .. })).count()
}

fn statics(sc: &Scenario) -> usize {
    sc.obstacles.iter().filter(|o| matches!(o, ObstacleSpec::Cylinder { motion: None, .. })).count()
}

fn movers(sc: &Scenario) -> usize {
    sc.obstacles.iter().filter(|o| o.is_dynamic()).count()
}

/// Checks what every world of every family guarantees, and each family's own rules.
fn check(suite: Suite, size: SuiteSize, level: Level, seed: u64) {
    let sc = suite.cell(size, level, seed);
    let what = format!("{suite} {size} {level} seed {seed}");
    sc.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(unreachable_targets(&sc, REACH_MARGIN_M).is_empty(), "{what}: a target is unreachable");
    assert_eq!(sc.targets.len(), 8, "{what}");
    let start = Vec2::new(sc.start.x, sc.start.y);
    let body = sc.vehicle.body_radius;
    for o in &sc.obstacles {
        let swept = trinav_core::Shape::Segment(o.swept());
        assert!(swept.surface_distance(start) > body, "{what}: {o:?} reaches the start");
        for t in &sc.targets {
            assert!(swept.surface_distance(t.position()) > t.radius, "{what}: {o:?} reaches a target");
        }
    }
    let i = level.index();
    let family = if suite == Suite::Mixed {
        let member = sc.name.rsplit('-').next().unwrap();
        member.parse::<Suite>().unwrap_or_else(|e| panic!("{what}: {e}"))
    } else {
        suite
    };
    match family.family_rules(size).unwrap() {
        FamilyRules::Forest(r) => {
            assert_eq!((statics(&sc), movers(&sc), walls(&sc)), (r.statics[i], r.movers[i], 0), "{what}");
            for o in sc.obstacles.iter().filter(|o| !o.is_dynamic()) {
                assert!((r.radius_m.0..=r.radius_m.1).contains(&o.radius()), "{what}: {o:?}");
            }
        }
        FamilyRules::Walls(r) => {
            assert_eq!((statics(&sc), movers(&sc)), (0, 0), "{what}");
            // Four perimeter walls, then one or two segments per piece.
            let pieces = walls(&sc) - 4;
            assert!((r.pieces[i]..=2 * r.pieces[i]).contains(&pieces), "{what}: {pieces} segments");
            assert!(sc.workspace.width() == r.side_m);
            for o in &sc.obstacles[4..] {
                let d = trinav_core::Shape::Segment(o.swept()).surface_distance(start);
                assert!(d >= r.clearances.start_m, "{what}: a wall {d:.2} m from the start");
            }
        }
        FamilyRules::Arena(r) => {
            assert_eq!((statics(&sc), movers(&sc), walls(&sc)), (r.posts[i], 0, 4), "{what}");
            for side in [sc.workspace.width(), sc.workspace.height()] {
                assert!((r.room_m.0..=r.room_m.1).contains(&side), "{what}: room {side}");
            }
            assert!(
                sc.obstacles.iter().filter(|o| !o.is_dynamic() && o.radius() < 0.05).count() == r.posts[i]
            );
        }
        FamilyRules::Traffic(r) => {
            assert_eq!((statics(&sc), walls(&sc)), (0, 0), "{what}");
            assert_eq!(movers(&sc), r.movers[i] + r.pendulums[i], "{what}");
            for o in &sc.obstacles {
                let ObstacleSpec::Cylinder {
                    motion: Some(Motion::Linear { speed, .. } | Motion::Pendulum { speed, .. }),
                    ..
                } = o
                else {
                    panic!("{what}: {o:?}")
                };
                assert!((r.speed_mps.0..=r.speed_mps.1).contains(speed), "{what}: {o:?}");
            }
        }
        FamilyRules::Mixed(_) => panic!("{what}: a mixed world names its member"),
    }
}

#[test]
fn every_cell_of_every_family_is_feasible_over_many_seeds() {
    for suite in FAMILIES {
        for size in SuiteSize::ALL {
            for level in Level::ALL {
                for seed in 0..24 {
                    check(suite, size, level, seed);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn any_layout_seed_gives_a_feasible_world(f in 0usize..5, big in any::<bool>(), lv in 0usize..4, seed in any::<u64>()) {
        let size = if big { SuiteSize::S20 } else { SuiteSize::S5 };
        check(FAMILIES[f], size, Level::ALL[lv], seed);
    }
}

#[test]
fn same_seed_same_world_and_seeds_differ() {
    for suite in FAMILIES {
        for size in SuiteSize::ALL {
            let a = suite.cell(size, Level::High, 5);
            assert_eq!(a, suite.cell(size, Level::High, 5), "{suite} {size}");
            assert_eq!(a.to_toml_string(), suite.cell(size, Level::High, 5).to_toml_string());
            assert_ne!(a, suite.cell(size, Level::High, 6), "{suite} {size}");
            // Training layouts (offset 2^32) are other worlds than test layouts.
            assert_ne!(a, suite.cell(size, Level::High, 5 + (1 << 32)), "{suite} {size}");
        }
    }
    // Families differ from each other on the same seed, and mixed is not a copy of its member.
    let forest = Suite::Forest.cell(SuiteSize::S5, Level::High, 3);
    assert_ne!(forest.obstacles, Suite::Traffic.cell(SuiteSize::S5, Level::High, 3).obstacles);
    for seed in 0..16 {
        let m = Suite::Mixed.cell(SuiteSize::S5, Level::High, seed);
        let member: Suite = m.name.rsplit('-').next().unwrap().parse().unwrap();
        assert_ne!(m.obstacles, member.cell(SuiteSize::S5, Level::High, seed).obstacles);
    }
}

#[test]
fn mixed_draws_every_member() {
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..64 {
        let m = Suite::Mixed.cell(SuiteSize::S20, Level::Low, seed);
        seen.insert(m.name.rsplit('-').next().unwrap().to_string());
    }
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), ["arena", "forest", "traffic", "walls"]);
}

#[test]
fn the_feasibility_filter_refuses_a_sealed_target() {
    // A ring of wall around one target: valid as a scenario, but not feasible.
    let mut sc = Suite::Forest.cell(SuiteSize::S5, Level::None, 0);
    assert!(is_feasible(&sc));
    let t = sc.targets[0].position();
    let c = [(-0.3, -0.3), (0.3, -0.3), (0.3, 0.3), (-0.3, 0.3), (-0.3, -0.3)];
    for w in c.windows(2) {
        let (a, b) = (t + Vec2::new(w[0].0, w[0].1), t + Vec2::new(w[1].0, w[1].1));
        sc.obstacles.push(ObstacleSpec::wall(a, b, 0.05));
    }
    sc.validate().unwrap();
    assert!(!is_feasible(&sc));
}

#[test]
fn descriptions_record_the_family_parameters_and_round_trip() {
    for suite in Suite::ALL {
        for size in SuiteSize::ALL {
            let d = suite.description(size);
            let json = serde_json::to_string(&d).unwrap();
            let back: SuiteDescription = serde_json::from_str(&json).unwrap();
            assert_eq!(back, d, "{json}");
            match (suite, &d) {
                (Suite::Paper | Suite::PaperV1 | Suite::Dense, SuiteDescription::Rules(r)) => {
                    // Written exactly as the rules alone, as manifests did before families.
                    assert_eq!(json, serde_json::to_string(r).unwrap());
                }
                (_, SuiteDescription::Family { rules, .. }) => {
                    assert_eq!(rules.name(), suite.as_str());
                    assert!(json.contains(&format!("\"family\":\"{suite}\"")), "{json}");
                }
                _ => panic!("{suite}: {json}"),
            }
        }
    }
    // A changed parameter is a different description.
    let a = Suite::Forest.description(SuiteSize::S5);
    let mut r = ForestRules::for_size(SuiteSize::S5);
    r.gap_m += 0.01;
    assert_ne!(
        a,
        SuiteDescription::Family {
            revision: trinav_sim::family::GENERATOR_REVISION,
            rules: FamilyRules::Forest(r)
        }
    );
    let _ = (
        WallsRules::for_size(SuiteSize::S5),
        ArenaRules::for_size(SuiteSize::S5),
        TrafficRules::for_size(SuiteSize::S5),
    );
}

/// Regression: with 0.6 m of start clearance a wall could lie across the start heading
/// closer than the vehicle can turn away (the oracle hit it 1.3 s after the start in
/// walls-20-moderate-4 and mixed-5-moderate-5). The clearance now covers the turn radius,
/// the body, the wall's half thickness and a margin for the yaw-rate lag.
#[test]
fn no_wall_lies_across_the_start_closer_than_the_vehicle_can_turn() {
    let v = trinav_sim::VehicleConfig::default();
    for size in SuiteSize::ALL {
        let r = WallsRules::for_size(size);
        assert!(
            r.clearances.start_m >= v.speed / v.r_max + v.body_radius + 0.5 * r.thickness_m + 0.3,
            "{r:?}"
        );
    }
}
