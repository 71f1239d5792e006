//! Navigation environment, learned planner and checkpoint compatibility.

use trinav_core::{Beam, Planner};
use trinav_grid::GridConfig;
use trinav_nav::train::{env_meta, trainer};
use trinav_nav::{LearnedError, LearnedPlanner, MetaError, NavEnv, NavEnvConfig};
use trinav_ppo::{Env, Policy, PpoConfig};

fn small_ppo() -> PpoConfig {
    PpoConfig { n_envs: 1, n_steps: 64, batch_size: 32, n_epochs: 1, ..PpoConfig::paper() }
}

fn checkpoint(cfg: &NavEnvConfig, dir: &std::path::Path) {
    checkpoint_with(cfg, &small_ppo(), dir);
}

fn checkpoint_with(cfg: &NavEnvConfig, ppo: &PpoConfig, dir: &std::path::Path) {
    let t = trainer(cfg, ppo, 7).unwrap();
    t.save_checkpoint(dir, &env_meta(cfg, Some("test")).unwrap().to_json()).unwrap();
}

#[test]
fn observation_sizes() {
    let map = NavEnv::new(NavEnvConfig::default()).unwrap();
    assert_eq!(map.obs_dim(), 68);
    let nomap = NavEnv::new(NavEnvConfig { use_map: false, ..Default::default() }).unwrap();
    assert_eq!(nomap.obs_dim(), 10);
    assert_eq!((map.action_low(), map.action_high()), (vec![-1.0], vec![1.0]));
}

#[test]
fn invalid_config_names_field() {
    let mut cfg = NavEnvConfig::default();
    cfg.reward.c1 = -0.5;
    let e = NavEnv::new(cfg).err().unwrap();
    assert_eq!(e.field, "reward.c1");
    let cfg = NavEnvConfig { grid: GridConfig { reduce_to: 7, ..Default::default() }, ..Default::default() };
    let e = NavEnv::new(cfg).err().unwrap();
    assert!(e.field.starts_with("grid"), "{e}");
}

#[test]
fn reset_is_deterministic_and_episodes_end() {
    let mut a = NavEnv::new(NavEnvConfig::default()).unwrap();
    let mut b = NavEnv::new(NavEnvConfig::default()).unwrap();
    let (mut oa, mut ob) = (vec![0.0; 68], vec![0.0; 68]);
    a.reset(42, &mut oa);
    b.reset(42, &mut ob);
    assert_eq!(oa, ob);
    // l and Psi are in [0, 1]; the grid holds the target valley or nothing negative below -1.
    assert!(oa[64..].iter().all(|v| (0.0..=1.0).contains(v)), "{:?}", &oa[64..]);
    let mut steps = 0;
    loop {
        let sa = a.step(&[0.3], &mut oa);
        let sb = b.step(&[0.3], &mut ob);
        assert_eq!(sa, sb);
        assert_eq!(oa, ob);
        assert!(sa.reward.is_finite());
        assert!(oa.iter().all(|v| v.is_finite() && (-1.0..=1.0).contains(v)));
        steps += 1;
        if sa.terminated || sa.truncated {
            // Circling at 0.3 rad/s never reaches a target this far away: collision,
            // exit or timeout. Terminal rewards are -R_bar; a timeout is a truncation.
            assert_eq!(sa.success, Some(false));
            if sa.terminated {
                assert_eq!(sa.reward, -10.0);
            }
            break;
        }
        assert!(steps <= 512);
    }
}

#[test]
fn learned_planner_sees_what_the_env_built() {
    parity(NavEnvConfig::default(), "same-obs");
}

#[test]
fn learned_planner_follows_the_checkpoints_signed_bearing() {
    let cfg = NavEnvConfig { signed_bearing: true, ..NavEnvConfig::default() };
    let obs = parity(cfg, "same-obs-signed");
    // Psi(t) is obs[65]: with the sign kept it takes negative values in some episode step.
    assert!(obs.iter().any(|o| o[65] < 0.0), "signed Psi never negative");
}

#[test]
fn learned_planner_follows_the_checkpoints_map_with_ranges() {
    let cfg = NavEnvConfig { map_with_ranges: true, ..NavEnvConfig::default() };
    assert_eq!(NavEnv::new(cfg.clone()).unwrap().obs_dim(), 74);
    let obs = parity(cfg.clone(), "same-obs-ranges");
    // The tail holds ranges in [0, 1]; the 20 x 20 m training world has cylinders within 4 m at
    // some step, so some reading is below 1; t-1 is the previous step's t.
    assert!(obs.iter().all(|o| o[68..].iter().all(|v| (0.0..=1.0).contains(v))));
    // The tail is the simulator's readings / max range, "no return" = 1.
    let mut env = NavEnv::new(cfg.clone()).unwrap();
    let mut o = vec![0.0; 74];
    let mut returns = 0;
    for seed in 0..20 {
        env.reset(seed, &mut o);
        for _ in 0..100 {
            let want: Vec<f32> = env
                .sim()
                .unwrap()
                .ranges()
                .iter()
                .map(|r| r.map_or(1.0, |d| (d / 4.0).min(1.0) as f32))
                .collect();
            assert_eq!(&o[68..71], &want[..]);
            returns += want.iter().filter(|&&v| v < 1.0).count();
            if env.step(&[0.4], &mut o).terminated {
                break;
            }
        }
    }
    assert!(returns > 0, "no beam returned in 20 episodes");
    for w in obs.windows(2) {
        assert_eq!(w[1][71..74], w[0][68..71]);
    }
    // Without the map the option changes nothing (the 10 inputs hold the ranges already).
    let nomap = NavEnvConfig { use_map: false, map_with_ranges: true, ..NavEnvConfig::default() };
    assert_eq!(NavEnv::new(nomap).unwrap().obs_dim(), 10);
}

/// Drive the env with the policy's own actions, and run the learned planner on the
/// simulator's planner input at the same time: the commands must agree exactly. Returns the
/// observations seen.
fn parity(cfg: NavEnvConfig, name: &str) -> Vec<Vec<f32>> {
    parity_with(cfg, &small_ppo(), name)
}

fn parity_with(cfg: NavEnvConfig, ppo: &PpoConfig, name: &str) -> Vec<Vec<f32>> {
    let dir = tempdir(name);
    checkpoint_with(&cfg, ppo, &dir);
    let mut policy = Policy::load(&dir).unwrap();
    let mut env = NavEnv::new(cfg).unwrap();
    let beams = Beam::default_three();
    let mut lp = LearnedPlanner::from_policy(policy.clone(), "p", &beams, 4.0, None).unwrap();
    let mut obs = vec![0.0; env.obs_dim()];
    env.reset(3, &mut obs);
    let diag = {
        let ws = &env.sim().unwrap().scenario().workspace;
        ws.width().hypot(ws.height())
    };
    lp.set_workspace_diagonal(diag);
    lp.reset();
    let mut act = [0.0f32];
    let mut seen = Vec::new();
    for _ in 0..60 {
        policy.act(&obs, &mut act);
        let r_planner = lp.plan(&env.sim().unwrap().planner_input());
        assert_eq!(lp.last_state(), &obs[..]);
        assert_eq!(r_planner, act[0] as f64);
        seen.push(obs.clone());
        if env.step(&act, &mut obs).terminated {
            break;
        }
    }
    seen
}

#[test]
fn mismatched_checkpoints_are_refused() {
    let dir = tempdir("mismatch");
    checkpoint(&NavEnvConfig::default(), &dir);
    let beams = Beam::default_three();
    // Matches.
    LearnedPlanner::load(&dir, "p", &beams, 4.0, Some(&GridConfig::default())).unwrap();
    // A different grid configuration.
    let other = GridConfig { sigma_cells: 4.0, ..Default::default() };
    match LearnedPlanner::load(&dir, "p", &beams, 4.0, Some(&other)) {
        Err(LearnedError::Meta(MetaError::Mismatch { field, .. })) => assert_eq!(field, "grid"),
        other => panic!("expected a grid mismatch, got {other:?}"),
    }
    // Four beams instead of three (wrong input size).
    let mut four = beams.clone();
    four.push(Beam::at(std::f64::consts::PI));
    let e = LearnedPlanner::load(&dir, "p", &four, 4.0, None).unwrap_err();
    assert!(e.to_string().contains("sensors.beams"), "{e}");
    // Another max range.
    let e = LearnedPlanner::load(&dir, "p", &beams, 2.0, None).unwrap_err();
    assert!(e.to_string().contains("sensors.max_range"), "{e}");
    // A no-map checkpoint asked to run with a grid.
    let dir2 = tempdir("nomap");
    checkpoint(&NavEnvConfig { use_map: false, ..Default::default() }, &dir2);
    let e = LearnedPlanner::load(&dir2, "p", &beams, 4.0, Some(&GridConfig::default())).unwrap_err();
    assert!(e.to_string().contains("use_map"), "{e}");
    LearnedPlanner::load(&dir2, "p", &beams, 4.0, None).unwrap();
}

#[test]
fn non_navigation_checkpoint_is_refused() {
    let dir = tempdir("notnav");
    let t = trainer(&NavEnvConfig::default(), &small_ppo(), 1).unwrap();
    t.save_checkpoint(&dir, &serde_json::json!({"kind": "pendulum"})).unwrap();
    let e = LearnedPlanner::load(&dir, "p", &Beam::default_three(), 4.0, None).unwrap_err();
    assert!(matches!(e, LearnedError::Meta(MetaError::NotNav(_))), "{e}");
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("trinav-nav-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn config_toml_roundtrip() {
    let cfg = NavEnvConfig {
        world: trinav_nav::WorldDistribution::Suite {
            suite: trinav_sim::Suite::Dense,
            cells: vec![
                (trinav_sim::SuiteSize::S5, trinav_sim::Level::High),
                (trinav_sim::SuiteSize::S20, trinav_sim::Level::Low),
            ],
        },
        ..Default::default()
    };
    let s = toml::to_string(&cfg).unwrap();
    let back: NavEnvConfig = toml::from_str(&s).unwrap();
    assert_eq!(back, cfg, "{s}");
    assert!(toml::from_str::<NavEnvConfig>("bogus = 1").is_err());
}

#[test]
fn blocker_curriculum_puts_one_cylinder_on_the_line() {
    use rand::SeedableRng;
    use trinav_nav::env::{randomize, sample_world};
    use trinav_nav::{Blocker, Randomization};
    use trinav_sim::ObstacleSpec;
    let world = trinav_nav::WorldDistribution::PaperTraining;
    let on =
        Randomization { blocker: Some(Blocker { prob: 1.0, ..Default::default() }), ..Default::default() };
    let off =
        Randomization { blocker: Some(Blocker { prob: 0.0, ..Default::default() }), ..Default::default() };
    let mut placed = 0;
    for seed in 0..50u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (base, target) = sample_world(&world, &mut rng);
        let (mut with, mut without) = (base.clone(), base.clone());
        randomize(&mut with, target, &on, &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        randomize(&mut without, target, &off, &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        assert_eq!(without.obstacles, base.obstacles, "prob 0 adds nothing");
        if with.obstacles.len() == base.obstacles.len() {
            continue;
        }
        assert_eq!(with.obstacles.len(), base.obstacles.len() + 1);
        placed += 1;
        let ObstacleSpec::Cylinder { x, y, radius, motion } = *with.obstacles.last().unwrap() else {
            panic!("the blocker is a cylinder")
        };
        assert_eq!((radius, motion), (0.2, None));
        let (sx, sy) = (with.start.x, with.start.y);
        let (tx, ty) = (with.targets[target].x, with.targets[target].y);
        let len = (tx - sx).hypot(ty - sy);
        let (dx, dy) = ((tx - sx) / len, (ty - sy) / len);
        let along = (x - sx) * dx + (y - sy) * dy;
        let lateral = -(x - sx) * dy + (y - sy) * dx;
        assert!(lateral.abs() <= 0.1 + 1e-12, "lateral {lateral}");
        assert!(along >= 0.6 - 1e-12 && along <= 0.7 * len + 1e-12, "along {along} of {len}");
        assert!(along >= 0.3 * len - 1e-12);
        // The generated world with the blocker is still a valid scenario.
        trinav_sim::Sim::new(&with, target, &Default::default()).unwrap();
    }
    // 20 x 20 targets are far away: nothing prevents placement.
    assert_eq!(placed, 50);
}

#[test]
fn mix_draws_every_suite_and_the_blocker_keeps_every_world_valid() {
    use rand::SeedableRng;
    use trinav_nav::env::{randomize, sample_world};
    use trinav_nav::{Blocker, Randomization};
    use trinav_sim::{Level, Suite, SuiteSize};
    // Small rooms put other targets near the line to the episode's target; the blocker
    // must keep clear of all of them, or the world is invalid.
    let suites = vec![Suite::Paper, Suite::Walls, Suite::Arena];
    let world = trinav_nav::WorldDistribution::Mix {
        suites: suites.clone(),
        cells: vec![(SuiteSize::S5, Level::High), (SuiteSize::S20, Level::Low)],
    };
    let on =
        Randomization { blocker: Some(Blocker { prob: 1.0, ..Default::default() }), ..Default::default() };
    let mut seen = std::collections::HashSet::new();
    for seed in 0..300u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut s, target) = sample_world(&world, &mut rng);
        seen.insert(s.name.split('-').next().unwrap().to_string());
        randomize(&mut s, target, &on, &mut rng);
        if let Err(e) = trinav_sim::Sim::new(&s, target, &Default::default()) {
            panic!("seed {seed}, {}: {e}", s.name);
        }
    }
    for suite in suites {
        assert!(seen.contains(suite.as_str()), "{} never drawn: {seen:?}", suite.as_str());
    }
    let mut cfg = NavEnvConfig {
        world: trinav_nav::WorldDistribution::Mix {
            suites: vec![],
            cells: vec![(SuiteSize::S5, Level::Low)],
        },
        ..Default::default()
    };
    assert_eq!(NavEnv::new(cfg.clone()).err().unwrap().field, "world.suites");
    cfg.world = trinav_nav::WorldDistribution::Mix { suites: vec![Suite::Forest], cells: vec![] };
    assert_eq!(NavEnv::new(cfg).err().unwrap().field, "world.cells");
}

#[test]
fn blocker_out_of_range_is_refused_by_name() {
    let mut cfg = NavEnvConfig::default();
    cfg.randomization.blocker = Some(trinav_nav::Blocker { prob: 1.5, ..Default::default() });
    assert_eq!(NavEnv::new(cfg.clone()).err().unwrap().field, "randomization.blocker.prob");
    cfg.randomization.blocker = Some(trinav_nav::Blocker { along: (0.7, 0.3), ..Default::default() });
    assert_eq!(NavEnv::new(cfg.clone()).err().unwrap().field, "randomization.blocker.along");
    cfg.randomization.blocker = Some(trinav_nav::Blocker { radius: f64::NAN, ..Default::default() });
    assert_eq!(NavEnv::new(cfg).err().unwrap().field, "randomization.blocker.radius");
    let toml = "[randomization]\nblocker = { prob = 0.25, lateral_m = 0.3 }\n";
    let cfg: NavEnvConfig = toml::from_str(toml).unwrap();
    assert_eq!(cfg.randomization.blocker.unwrap().lateral_m, 0.3);
    assert!(toml::from_str::<NavEnvConfig>("[randomization]\nblocker = { p = 1 }\n").is_err());
}

#[test]
fn without_a_target_mark_the_reward_still_knows_when_the_target_is_in_the_grid() {
    use trinav_core::{Pose2, Vec2};
    use trinav_grid::TargetCombine;
    let beams = Beam::default_three();
    let cfg = |tc| GridConfig { target_combine: tc, coverage_m: 4.0, ..Default::default() };
    let pose = Pose2::new(0.0, 0.0, 0.5);
    let at = |d: f64| pose.body_to_world(Vec2::new(d, 0.3));
    let mut out = vec![0.0; 68];
    for (tc, d, want_negative) in [
        (TargetCombine::None, 1.0, true),
        (TargetCombine::None, 2.5, false),
        (TargetCombine::Min, 1.0, true),
        (TargetCombine::Min, 2.5, false),
    ] {
        let mut obs = trinav_nav::Observer::new(Some(cfg(tc)), &beams, 4.0).unwrap();
        let g = obs.reset(0.0, pose, &[None, None, None], at(d), 10.0, &mut out);
        assert_eq!(g.target_in_grid, want_negative, "{tc:?} target {d} m ahead");
        if tc == TargetCombine::None {
            assert!(out[..64].iter().all(|&v| v == 0.0), "no mark at all");
        }
    }
}

#[test]
fn the_beyond_paper_configs_parse_and_differ_from_their_presets_as_documented() {
    use trinav_nav::presets::preset;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    for (file, base) in [("avoid-map.toml", "paper-standard"), ("avoid-nomap.toml", "paper-nomap")] {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        let cfg: NavEnvConfig = toml::from_str(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        NavEnv::new(cfg.clone()).unwrap_or_else(|e| panic!("{file}: {e}"));
        // Undo the documented changes: what is left is the preset's environment.
        let mut undone = cfg.clone();
        assert!(undone.signed_bearing);
        undone.signed_bearing = false;
        assert_eq!(undone.randomization.blocker.take(), Some(trinav_nav::Blocker::default()));
        // (The no-map file's [grid] is unused; it equals the preset's.)
        if cfg.use_map {
            assert_eq!(undone.grid.target_combine, trinav_grid::TargetCombine::None);
            undone.grid.target_combine = trinav_grid::TargetCombine::Min;
            // Measured on a 4 x 4 m grid (the presets use the paper's 2 x 2 m).
            assert_eq!(undone.grid.coverage_m, trinav_nav::presets::AVOID_COVERAGE_M);
            undone.grid.coverage_m = trinav_nav::presets::MAP_COVERAGE_M;
        }
        assert_eq!(undone, preset(base).unwrap().env, "{file}");
    }
}

/// Every experiment config under configs/exp/ (docs/training.md's commands) still parses
/// and validates: `ppo-*.toml` as PPO overrides of the paper's settings, the others as
/// whole environments.
#[test]
fn every_experiment_config_parses_and_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        if name.starts_with("ppo-") {
            let cfg = trinav_ppo::PpoConfig::paper()
                .merge_toml_str(&text)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            cfg.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        } else {
            let cfg: NavEnvConfig = toml::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
            NavEnv::new(cfg).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        n += 1;
    }
    assert!(n >= 20, "{n} configs in {}", dir.display());
}

/// The teacher only labels: the same actions give the same observations and rewards with
/// it or without it, and its labels are commands within the bounds.
#[test]
fn a_teacher_labels_states_without_changing_the_episode() {
    use trinav_nav::{TeacherConfig, TeacherKnowledge};
    let base = trinav_nav::presets::preset("paper-standard").unwrap().env;
    for knows in [TeacherKnowledge::Oracle, TeacherKnowledge::Seen, TeacherKnowledge::SeenStill] {
        let with =
            NavEnvConfig { teacher: Some(TeacherConfig { knows, ..Default::default() }), ..base.clone() };
        let (mut a, mut b) = (NavEnv::new(base.clone()).unwrap(), NavEnv::new(with).unwrap());
        let (mut oa, mut ob) = (vec![0.0; 68], vec![0.0; 68]);
        let mut label = [0.0f32];
        for ep in 0..3u64 {
            a.reset(ep, &mut oa);
            b.reset(ep, &mut ob);
            assert!(!a.teacher_action(&mut label), "no teacher configured");
            for k in 0..150 {
                assert!(b.teacher_action(&mut label), "{knows:?}: no label at step {k}");
                assert!((-1.0..=1.0).contains(&label[0]), "{knows:?}: label {}", label[0]);
                let act = [(0.3 * k as f32).sin()];
                let (sa, sb) = (a.step(&act, &mut oa), b.step(&act, &mut ob));
                assert_eq!(sa, sb);
                assert_eq!(oa, ob);
                if sa.done() {
                    assert!(!b.teacher_action(&mut label), "a finished episode has no label");
                    break;
                }
            }
        }
    }
}

/// The `seen` teacher knows only what the beams returned: with a cylinder beside the
/// front beam (missed by it, but in the vehicle's way) it flies at the target as if the
/// world were empty, while the oracle already turns away.
#[test]
fn the_seen_teacher_ignores_what_no_beam_returned() {
    use trinav_nav::{Teacher, TeacherConfig, TeacherKnowledge};
    use trinav_sim::{Scenario, Sim, SimOptions};
    let world = |obstacles: &str| {
        Scenario::from_toml_str(&format!(
            "name = \"t\"\nworkspace = {{ x_min = -4.0, x_max = 4.0, y_min = -4.0, y_max = 4.0 }}\n\
             start = {{ x = 0.0, y = 0.0, yaw = 0.0 }}\ntargets = [{{ x = 3.5, y = 0.0 }}]\n\
             obstacles = [{obstacles}]\n"
        ))
        .unwrap()
    };
    let opts = SimOptions { sensor_noise: false, ..SimOptions::default() };
    let label = |sc: &Scenario, knows| {
        let sim = Sim::new(sc, 0, &opts).unwrap();
        let mut t = Teacher::new(&TeacherConfig { knows, ..Default::default() }).unwrap();
        t.reset(&sim);
        (t.action(&sim), t.seen_count())
    };
    // Centre 0.25 m off the line: the front beam passes 0.05 m from its surface, the body
    // (0.07 m) plus the oracle's margin (0.05 m) would not.
    let blocked = world("{ shape = \"cylinder\", x = 1.5, y = 0.25, radius = 0.2 }");
    let empty = world("");
    let (seen, n_seen) = label(&blocked, TeacherKnowledge::Seen);
    assert_eq!(n_seen, 0);
    assert_eq!(seen, label(&empty, TeacherKnowledge::Oracle).0);
    assert_ne!(label(&blocked, TeacherKnowledge::Oracle).0, seen);
    assert_eq!(label(&blocked, TeacherKnowledge::SeenStill).0, seen, "nothing returned, nothing known");

    // A cylinder on the line that the front beam returns, moving off it to the left: the
    // `seen` teacher knows where it goes, the `seen-still` teacher only where it is now, so
    // it commands what the oracle commands for a cylinder that stays there.
    let mover = world(
        "{ shape = \"cylinder\", x = 1.2, y = 0.0, radius = 0.2, \
         motion = { kind = \"linear\", to_x = 1.2, to_y = 3.0, speed = 0.5 } }",
    );
    let still = world("{ shape = \"cylinder\", x = 1.2, y = 0.0, radius = 0.2 }");
    let (on_still, n) = label(&mover, TeacherKnowledge::SeenStill);
    assert_eq!(n, 1, "the front beam returns it");
    assert_eq!(on_still, label(&still, TeacherKnowledge::Oracle).0);
    assert_ne!(
        on_still,
        label(&mover, TeacherKnowledge::Seen).0,
        "the motion changes the seen teacher's choice"
    );
}

/// Range history and the previous command: 74 + 2 x 3 + 1 = 81 inputs, the training env
/// and the learned planner build the same state, the history rows are the earlier steps'
/// t rows, and the last input is the applied command (clipped to the bounds).
#[test]
fn learned_planner_follows_the_checkpoints_range_history_and_previous_command() {
    let cfg = NavEnvConfig {
        map_with_ranges: true,
        range_history: 2,
        previous_command: true,
        ..NavEnvConfig::default()
    };
    assert_eq!(NavEnv::new(cfg.clone()).unwrap().obs_dim(), 81);
    let obs = parity(cfg.clone(), "same-obs-history");
    assert!(obs.len() > 3);
    for w in obs.windows(3) {
        // t-2 (74..77) is t (68..71) two states earlier, t-3 (77..80) is t-2 one earlier.
        assert_eq!(w[2][74..77], w[0][68..71]);
        assert_eq!(w[2][77..80], w[1][74..77]);
    }
    // The first state repeats the first reading in every history row, with command 0.
    assert_eq!(obs[0][74..77], obs[0][68..71]);
    assert_eq!(obs[0][80], 0.0);
    let mut env = NavEnv::new(cfg).unwrap();
    let mut o = vec![0.0; 81];
    env.reset(1, &mut o);
    env.step(&[0.4], &mut o);
    assert_eq!(o[80], 0.4);
    env.step(&[-3.0], &mut o);
    assert_eq!(o[80], -1.0, "the applied command is the clipped one");
    let bad = NavEnvConfig { range_history: 9, ..NavEnvConfig::default() };
    assert_eq!(bad.validate().unwrap_err().field, "range_history");
    let oracle = trinav_planners::OracleConfig { horizon_steps: 0, ..Default::default() };
    let teacher = Some(trinav_nav::TeacherConfig { oracle, ..Default::default() });
    let bad = NavEnvConfig { teacher, ..NavEnvConfig::default() };
    assert_eq!(bad.validate().unwrap_err().field, "teacher.oracle.horizon_steps");
}

/// The asymmetric critic's privileged features describe the true world in the body
/// frame, nearest surface first: a static cylinder ahead, a mover on the left coming
/// towards the line, a wall behind, empty slots, the workspace edges and the target.
#[test]
fn privileged_features_describe_the_nearest_obstacles_in_the_body_frame() {
    use trinav_nav::privileged::{features, LEN, NEAREST};
    use trinav_sim::{Scenario, Sim, SimOptions};
    let sc = Scenario::from_toml_str(
        "name = \"p\"\nworkspace = { x_min = -4.0, x_max = 4.0, y_min = -3.0, y_max = 3.0 }\n\
         start = { x = 0.0, y = 0.0, yaw = 1.5707963267948966 }\ntargets = [{ x = 0.0, y = 2.5 }]\n\
         obstacles = [\n\
         { shape = \"cylinder\", x = 0.0, y = 1.5, radius = 0.2 },\n\
         { shape = \"cylinder\", x = -2.0, y = 0.5, radius = 0.1, motion = { kind = \"linear\", to_x = 2.0, to_y = 0.5, speed = 0.3 } },\n\
         { shape = \"wall\", x1 = -1.0, y1 = -1.0, x2 = 1.0, y2 = -1.0, thickness = 0.2 },\n\
         ]\n",
    )
    .unwrap();
    let sim = Sim::new(&sc, 0, &SimOptions { sensor_noise: false, ..SimOptions::default() }).unwrap();
    let u = sim.state().u as f32;
    let mut f = vec![f32::NAN; LEN];
    features(&sim, &mut f);
    let close = |a: f32, b: f32| (a - b).abs() < 1e-4;
    let ok = |slot: usize, want: [f32; 6]| {
        let got = &f[slot * 6..slot * 6 + 6];
        assert!(got.iter().zip(want).all(|(g, w)| close(*g, w)), "slot {slot}: {got:?}, want {want:?}");
    };
    // Heading +y: body x is world +y, body y is world -x.
    // The wall: surface 0.9 m behind, static, so it closes at the vehicle's speed from behind.
    ok(0, [1.0, 0.9, -0.9, 0.0, -u, 0.0]);
    // The cylinder ahead: surface 1.3 m ahead.
    ok(1, [1.0, 1.3, 1.3, 0.0, -u, 0.0]);
    // The mover at (-2, 0.5) moving +x at 0.3 m/s: body (0.5, 2), moving towards body -y.
    let d = (0.5f32.hypot(2.0)) - 0.1;
    let k = (0.5f32.hypot(2.0) - 0.1) / 0.5f32.hypot(2.0);
    ok(2, [1.0, d, 0.5 * k, 2.0 * k, -u, -0.3]);
    for slot in 3..NEAREST {
        ok(slot, [0.0, 5.0, 0.0, 0.0, 0.0, 0.0]);
    }
    let b = NEAREST * 6;
    assert_eq!(f[b..b + 4], [4.0, 4.0, 3.0, 3.0]);
    assert!(close(f[b + 4], 2.5) && close(f[b + 5], 0.0), "target {:?}", &f[b + 4..]);

    // The env offers them to the critic only when asked; the actor's inputs stay.
    use trinav_ppo::Env;
    let plain = NavEnv::new(NavEnvConfig::default()).unwrap();
    let asym = NavEnv::new(NavEnvConfig { privileged_critic: true, ..NavEnvConfig::default() }).unwrap();
    assert_eq!((plain.critic_extra_dim(), asym.critic_extra_dim()), (0, LEN));
    assert_eq!(plain.obs_dim(), asym.obs_dim());
}

#[test]
fn density_curriculum_opens_the_levels_in_order_and_only_in_training() {
    use trinav_nav::DensityCurriculum;
    use trinav_ppo::Env;
    use trinav_sim::{Level, Suite, SuiteSize};
    let c = DensityCurriculum { until: 0.6 };
    let open: Vec<usize> = [0.0, 0.29, 0.3, 0.59, 0.6, 1.0].iter().map(|&p| c.open_levels(3, p)).collect();
    assert_eq!(open, [1, 1, 2, 2, 3, 3]);
    assert_eq!(c.open_levels(1, 0.0), 1);
    let cells = vec![
        (SuiteSize::S5, Level::High),
        (SuiteSize::S5, Level::Low),
        (SuiteSize::S20, Level::Moderate),
        (SuiteSize::S20, Level::Low),
    ];
    let cfg = NavEnvConfig {
        world: trinav_nav::WorldDistribution::Suite { suite: Suite::Paper, cells },
        use_map: false,
        density_curriculum: Some(c),
        ..Default::default()
    };
    // The level of the world an env draws, over many resets.
    let levels = |env: &mut NavEnv| {
        let mut obs = vec![0.0f32; env.obs_dim()];
        let mut seen = std::collections::BTreeSet::new();
        for seed in 0..60 {
            env.reset(seed, &mut obs);
            seen.insert(env.sim().unwrap().scenario().name.split('-').nth(2).unwrap().to_string());
        }
        seen.into_iter().collect::<Vec<_>>()
    };
    let mut env = NavEnv::new(cfg.clone()).unwrap();
    assert_eq!(levels(&mut env), ["high", "low", "moderate"], "never told: every cell (evaluation)");
    env.set_training_progress(0.0);
    assert_eq!(levels(&mut env), ["low"]);
    env.set_training_progress(0.45);
    assert_eq!(levels(&mut env), ["low", "moderate"]);
    env.set_training_progress(0.6);
    assert_eq!(levels(&mut env), ["high", "low", "moderate"]);
    // Bad settings name the field.
    for until in [0.0, 1.5, f64::NAN] {
        let bad = NavEnvConfig { density_curriculum: Some(DensityCurriculum { until }), ..cfg.clone() };
        assert_eq!(NavEnv::new(bad).err().unwrap().field, "density_curriculum.until");
    }
    let paper = NavEnvConfig { world: trinav_nav::WorldDistribution::PaperTraining, ..cfg };
    assert_eq!(NavEnv::new(paper).err().unwrap().field, "density_curriculum");
}

#[test]
fn the_shield_in_the_environment_keeps_a_straight_flyer_off_what_it_sees() {
    use trinav_sim::{Level, Suite, SuiteSize};
    // paper-v1's 20 x 20 high worlds, where the counts below were measured (on `paper`'s,
    // whose movers have a smaller field, the straight flyer meets as many with as without).
    let cfg = NavEnvConfig {
        world: trinav_nav::WorldDistribution::Suite {
            suite: Suite::PaperV1,
            cells: vec![(SuiteSize::S20, Level::High)],
        },
        use_map: false,
        ..Default::default()
    };
    // A policy that always flies straight, over the same 40 training worlds: collisions
    // without the shield, with it; and the shielded episodes are deterministic.
    let collisions = |cfg: &NavEnvConfig| {
        let mut env = NavEnv::new(cfg.clone()).unwrap();
        let mut obs = vec![0.0f32; env.obs_dim()];
        let mut rewards = Vec::new();
        let mut hits = 0;
        for seed in 0..40 {
            env.reset(seed, &mut obs);
            loop {
                let s = env.step(&[0.0], &mut obs);
                rewards.push(s.reward);
                if s.terminated || s.truncated {
                    hits += usize::from(
                        env.sim().unwrap().termination() == Some(trinav_sim::Termination::Collision),
                    );
                    break;
                }
            }
        }
        (hits, rewards)
    };
    let shielded = NavEnvConfig { shield: Some(Default::default()), ..cfg.clone() };
    let (plain, _) = collisions(&cfg);
    let (with, rewards) = collisions(&shielded);
    // Not all: movers and posts returned too late still hit it (17 of 40 against 23).
    assert!(4 * with <= 3 * plain, "collisions: {with} with the shield, {plain} without");
    assert_eq!(collisions(&shielded).1, rewards);
    // A bad setting names the field.
    let bad = trinav_planners::ShieldConfig { clearance_m: -1.0, ..Default::default() };
    let e = NavEnv::new(NavEnvConfig { shield: Some(bad), ..cfg }).err().unwrap();
    assert_eq!(e.field, "shield.clearance_m");
}

#[test]
fn the_smoothness_penalty_costs_each_change_of_command_and_nothing_else() {
    let cfg = NavEnvConfig { use_map: false, ..Default::default() };
    let smooth = NavEnvConfig {
        reward: trinav_nav::reward::RewardConfig { c_smooth: 0.5, ..cfg.reward },
        ..cfg.clone()
    };
    let rewards = |cfg: &NavEnvConfig| {
        let mut env = NavEnv::new(cfg.clone()).unwrap();
        let mut obs = vec![0.0f32; env.obs_dim()];
        env.reset(7, &mut obs);
        let mut out = Vec::new();
        for k in 0..6 {
            // 0.5, 0.5, -0.5, -0.5, ...: a change of 1 rad/s every second step (half the
            // [-1, 1] span), the first from the 0 an episode starts with.
            let a = if (k / 2) % 2 == 0 { 0.5 } else { -0.5 };
            let s = env.step(&[a], &mut obs);
            out.push(s.reward as f64);
            assert!(!s.terminated && !s.truncated);
        }
        out
    };
    let (plain, with) = (rewards(&cfg), rewards(&smooth));
    let penalty: Vec<f64> = plain.iter().zip(&with).map(|(p, w)| ((p - w) * 1e4).round() / 1e4).collect();
    assert_eq!(penalty, [0.125, 0.0, 0.25, 0.0, 0.25, 0.0]);
    let bad =
        NavEnvConfig { reward: trinav_nav::reward::RewardConfig { c_smooth: 2.0, ..cfg.reward }, ..cfg };
    assert_eq!(NavEnv::new(bad).err().unwrap().field, "reward.c_smooth");
}

/// Remembered ranges: the learned planner builds exactly the env's state, and a return
/// stays in its sector after the beam has moved off it, until it expires.
#[test]
fn remembered_ranges_keep_a_return_in_its_sector_until_it_expires() {
    use trinav_core::{Pose2, Vec2};
    use trinav_nav::state::MemoryRanges;
    let mem = MemoryRanges { duration_s: 1.0, ..Default::default() };
    let cfg = NavEnvConfig { map_with_ranges: true, memory_ranges: Some(mem), ..NavEnvConfig::default() };
    assert_eq!(NavEnv::new(cfg.clone()).unwrap().obs_dim(), 74 + 16);
    let obs = parity(cfg, "same-obs-memory");
    assert!(obs.len() > 10);
    assert!(obs.iter().all(|o| o[74..].iter().all(|v| (0.0..=1.0).contains(v))));

    // A checkpoint whose remembered ranges are out of range is refused, naming the field.
    let dir = tempdir("bad-memory");
    checkpoint(
        &NavEnvConfig { map_with_ranges: true, memory_ranges: Some(mem), ..NavEnvConfig::default() },
        &dir,
    );
    let json = std::fs::read_to_string(dir.join("model.json")).unwrap();
    assert!(json.contains("\"sectors\": 16"), "{json}");
    std::fs::write(dir.join("model.json"), json.replace("\"sectors\": 16", "\"sectors\": 3")).unwrap();
    match LearnedPlanner::load(&dir, "p", &Beam::default_three(), 4.0, None) {
        Err(LearnedError::Setting(e)) => assert_eq!(e.field, "memory_ranges.sectors"),
        other => panic!("{:?}", other.err()),
    }

    // An observer alone: one front return 1 m ahead, then nothing for 1.5 s.
    let beams = Beam::default_three();
    let mut o = trinav_nav::Observer::new(None, &beams, 4.0).unwrap().with_memory_ranges(Some(mem)).unwrap();
    let mut out = vec![0.0; o.obs_len()];
    assert_eq!(out.len(), 10 + 16);
    let target = Vec2::new(10.0, 0.0);
    let pose = Pose2::new(0.0, 0.0, 0.0);
    o.reset(0.0, pose, &[Some(1.0), None, None], target, 10.0, &mut out);
    let front = beams[0].body_point(1.0).norm() / 2.0;
    assert!((out[10] as f64 - front).abs() < 1e-6, "sector 0 holds the front return: {}", out[10]);
    assert!(out[11..].iter().all(|&v| v == 1.0), "every other sector is empty");
    // Turned a quarter left, the same return lies to the right: sector 12 of 16.
    let turned = Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    for k in 1..=10 {
        o.observe(0.1 * k as f64, turned, &[None, None, None], target, &mut out);
    }
    assert!((out[10 + 12] as f64 - front).abs() < 1e-6, "remembered on the right after 1 s");
    assert_eq!(out[10], 1.0);
    o.observe(1.1, turned, &[None, None, None], target, &mut out);
    assert!(out[10..].iter().all(|&v| v == 1.0), "forgotten after duration_s");

    // Two successive returns of one beam 0.2 m apart, either side of sector 0: joined (0.25
    // m), the segment between them fills sector 0 at 0.4 m; kept isolated, it stays empty.
    use trinav_planners::HitPoint;
    let pts = [
        HitPoint { p: Vec2::new(0.4, 0.1), t: 0.0, beam: 0 },
        HitPoint { p: Vec2::new(0.4, -0.1), t: 0.1, beam: 0 },
    ];
    let mut sectors = [0.0f32; 16];
    let at_origin = Pose2::new(0.0, 0.0, 0.0);
    trinav_nav::state::write_memory_ranges(&mut sectors, &pts, at_origin, 2.0, 0.0, None);
    assert_eq!((sectors[0], sectors[1] < 1.0, sectors[15] < 1.0), (1.0, true, true));
    trinav_nav::state::write_memory_ranges(&mut sectors, &pts, at_origin, 2.0, 0.25, None);
    assert!((sectors[0] - 0.2).abs() < 1e-3, "joined: {}", sectors[0]);
    let other_beam = [pts[0], HitPoint { beam: 1, ..pts[1] }];
    trinav_nav::state::write_memory_ranges(&mut sectors, &other_beam, at_origin, 2.0, 0.25, None);
    assert_eq!(sectors[0], 1.0, "returns of different beams are not joined");

    // With ages: the front return's sector ages with it, a merge with a newer return makes
    // it young again, and an empty sector reads 1.
    let aged = MemoryRanges { age_s: 2.0, ..mem };
    let mut o = trinav_nav::Observer::new(None, &beams, 4.0).unwrap().with_memory_ranges(Some(aged)).unwrap();
    let mut out = vec![0.0; o.obs_len()];
    assert_eq!(out.len(), 10 + 32);
    o.reset(0.0, pose, &[Some(1.0), None, None], target, 10.0, &mut out);
    assert_eq!((out[26], out[27]), (0.0, 1.0));
    for k in 1..=5 {
        o.observe(0.1 * k as f64, pose, &[None, None, None], target, &mut out);
    }
    assert!((out[26] - 0.25).abs() < 1e-6, "0.5 s old of 2 s: {}", out[26]);
    o.observe(0.6, pose, &[Some(1.01), None, None], target, &mut out);
    assert_eq!(out[26], 0.0, "seen again");
    assert!(out[27..].iter().all(|&v| v == 1.0));

    for (bad, field) in [
        (MemoryRanges { age_s: 61.0, ..Default::default() }, "memory_ranges.age_s"),
        (MemoryRanges { join_m: 1.5, ..Default::default() }, "memory_ranges.join_m"),
        (MemoryRanges { sectors: 3, ..Default::default() }, "memory_ranges.sectors"),
        (MemoryRanges { duration_s: 0.0, ..Default::default() }, "memory_ranges.duration_s"),
        (MemoryRanges { reach_m: 25.0, ..Default::default() }, "memory_ranges.reach_m"),
        (MemoryRanges { max_points: 0, ..Default::default() }, "memory_ranges.max_points"),
    ] {
        let cfg = NavEnvConfig { memory_ranges: Some(bad), ..NavEnvConfig::default() };
        assert_eq!(cfg.validate().unwrap_err().field, field);
    }
}

/// The observer's reflection maps the state of a flight to the state of its mirror image
/// (world reflected in the x axis): grid, bearing, ranges, previous command and
/// remembered sectors alike.
#[test]
fn the_mirror_of_a_state_is_the_state_of_the_mirrored_flight() {
    use trinav_core::{Pose2, Vec2};
    let beams = Beam::default_three();
    let grid = GridConfig { coverage_m: 4.0, target_sigma_cells: Some(4.0), ..Default::default() };
    let make = || {
        trinav_nav::Observer::new(Some(grid.clone()), &beams, 4.0)
            .unwrap()
            .with_signed_bearing(true)
            .with_ranges_after_map(true)
            .with_range_history(1)
            .with_previous_command(true, 1.0)
            .with_memory_ranges(Some(trinav_nav::state::MemoryRanges { age_s: 2.0, ..Default::default() }))
            .unwrap()
    };
    let (mut a, mut b) = (make(), make());
    let (source, sign) = a.mirror().unwrap();
    let n = a.obs_len();
    assert_eq!((source.len(), n), (n, 64 + 4 + 6 + 3 + 1 + 16 + 16));
    let m = trinav_ppo::Mirror { obs_source: source.clone(), obs_sign: sign.clone(), act_sign: vec![-1.0] };
    m.validate(n, 1).unwrap();
    let (mut oa, mut ob) = (vec![0.0; n], vec![0.0; n]);
    let target = Vec2::new(3.0, 1.0);
    let flip = |v: Vec2| Vec2::new(v.x, -v.y);
    let mut pose = Pose2::new(0.0, 0.0, 0.2);
    let mirror_pose = |p: Pose2| Pose2::new(p.x, -p.y, -p.yaw);
    // Readings of the flight: something on the left, then ahead, then nothing.
    let readings =
        [[None, Some(0.8), None], [Some(1.5), Some(0.7), None], [Some(1.2), None, None], [None, None, None]];
    let swap = |r: [Option<f64>; 3]| [r[0], r[2], r[1]];
    a.reset(0.0, pose, &readings[0], target, 10.0, &mut oa);
    b.reset(0.0, mirror_pose(pose), &swap(readings[0]), flip(target), 10.0, &mut ob);
    let reflected = |oa: &[f32]| (0..n).map(|i| sign[i] * oa[source[i]]).collect::<Vec<f32>>();
    let close = |x: &[f32], y: &[f32]| x.iter().zip(y).all(|(p, q)| (p - q).abs() < 1e-6);
    assert!(close(&ob, &reflected(&oa)), "the first states mirror (to rounding)");
    for k in 1..12 {
        let r = 0.3 + 0.05 * k as f64;
        a.set_last_command(r);
        b.set_last_command(-r);
        pose = Pose2::new(pose.x + 0.05 * pose.yaw.cos(), pose.y + 0.05 * pose.yaw.sin(), pose.yaw + 0.1 * r);
        let rd = readings[k.min(3)];
        let t = 0.1 * k as f64;
        a.observe(t, pose, &rd, target, &mut oa);
        b.observe(t, mirror_pose(pose), &swap(rd), flip(target), &mut ob);
        let want = reflected(&oa);
        // The grid's resampling as it moves (Algorithm 1's shift and rotation on the cell
        // lattice) is not exactly mirror-symmetric, so the grid part agrees in the large;
        // everything else is exact.
        assert!(close(&ob[64..], &want[64..]), "step {k}: {:?} against {:?}", &ob[64..], &want[64..]);
        let gap: f32 = ob[..64].iter().zip(&want[..64]).map(|(x, y)| (x - y).abs()).sum();
        let mass: f32 = want[..64].iter().sum();
        assert!(gap < 0.1 * mass, "step {k}: grid gap {gap} of mass {mass}");
    }
    assert!(oa[84..100].iter().any(|&v| v < 1.0), "the memory holds the returns");
    assert!(oa[100..].iter().any(|&v| v > 0.0 && v < 1.0), "and their ages");
    assert!(oa[..64].iter().any(|&v| v != 0.0), "the grid holds marks");
}

/// The hold anchors are states with nothing in range and the target dead ahead: a zero
/// bearing now and a step before, every range "no return", nothing marked on the map;
/// the same each time they are asked for (a resumed run rebuilds them).
#[test]
fn hold_anchors_are_clear_states_with_the_target_dead_ahead() {
    let h = trinav_nav::config::HoldAnchors::default();
    for name in ["paper-standard-dagger", "paper-nomap-mix", "trinav"] {
        let env = NavEnv::new(trinav_nav::presets::preset(name).unwrap().env).unwrap();
        let anchors = env.anchors();
        assert_eq!(anchors.len(), h.worlds * h.steps / h.every, "{name}");
        assert_eq!(env.anchors(), anchors, "{name}");
        let distinct_l: std::collections::BTreeSet<u32> =
            anchors.iter().map(|a| a.obs[0].to_bits()).collect();
        for a in &anchors {
            assert_eq!(a.action, vec![0.0], "{name}");
            assert_eq!(a.obs.len(), env.obs_dim(), "{name}");
            match name {
                // 64 map features, then l, Psi, l(t-1), Psi(t-1): no obstacle marks (the
                // target's valley is negative), a zero bearing.
                "paper-standard-dagger" => {
                    assert!(a.obs[..64].iter().all(|g| *g <= 0.0), "{name}: {:?}", &a.obs[..64]);
                    assert!(a.obs[65].abs() < 1e-6 && a.obs[67].abs() < 1e-6, "{name}: {:?}", &a.obs[64..]);
                }
                // l, Psi, l(t-1), Psi(t-1), three ranges now and a step before (1: none).
                "paper-nomap-mix" => {
                    assert!(a.obs[1].abs() < 1e-6 && a.obs[3].abs() < 1e-6, "{name}: {:?}", a.obs);
                    assert!(a.obs[4..].iter().all(|r| *r == 1.0), "{name}: {:?}", a.obs);
                }
                _ => {}
            }
        }
        // Drawn from several worlds: the distances to the target differ.
        if name == "paper-nomap-mix" {
            assert!(distinct_l.len() >= h.worlds, "{name}: {} distinct distances", distinct_l.len());
        }
    }
}

/// With `keep_walls` a room's walls stay in the anchors' view: in the lab room every
/// anchor sees a wall (its three ranges after the map are not all "no return"), without it
/// none does; the bearing is zero either way, and the default does not keep them.
#[test]
fn hold_anchors_can_keep_a_rooms_walls_in_view() {
    use trinav_nav::config::HoldAnchors;
    let mut cfg = trinav_nav::presets::preset("trinav-lab").unwrap().env;
    assert!(!HoldAnchors::default().keep_walls);
    for keep_walls in [false, true] {
        cfg.hold_anchors = HoldAnchors { keep_walls, ..HoldAnchors::default() };
        let env = NavEnv::new(cfg.clone()).unwrap();
        let anchors = env.anchors();
        assert_eq!(anchors.len(), 32, "keep_walls {keep_walls}");
        for a in &anchors {
            // 64 map features, l, signed bearing, l(t-1), bearing(t-1), three ranges.
            assert_eq!(a.obs.len(), 71 + 3);
            assert!(a.obs[65].abs() < 1e-6 && a.obs[67].abs() < 1e-6, "{:?}", &a.obs[64..]);
            let walls_seen = a.obs[71..].iter().any(|r| *r < 1.0);
            assert_eq!(walls_seen, keep_walls, "{:?}", &a.obs[71..]);
        }
    }
}

/// A dead zone flies each world three times, the start heading off by -dz, 0 and +dz;
/// the anchors' bearing is then up to dz / pi. Out-of-range settings name their field.
#[test]
fn hold_anchors_with_a_dead_zone_and_their_settings() {
    use trinav_nav::config::HoldAnchors;
    let mut cfg = trinav_nav::presets::preset("paper-nomap-mix").unwrap().env;
    cfg.hold_anchors = HoldAnchors { dead_zone_rad: 0.05, every: 1, ..HoldAnchors::default() };
    let env = NavEnv::new(cfg.clone()).unwrap();
    let anchors = env.anchors();
    assert_eq!(anchors.len(), 3 * 8 * 8);
    let psi_max = anchors.iter().map(|a| a.obs[1]).fold(0.0f32, f32::max);
    let expect = 0.05 / std::f32::consts::PI;
    // The bearing grows as the vehicle closes in off the line (0.05 rad at the start).
    assert!(psi_max >= 0.99 * expect && psi_max < 2.0 * expect, "largest Psi {psi_max}, dead zone {expect}");
    let first = anchors.iter().step_by(8).map(|a| a.obs[1]);
    assert!(
        first.clone().all(|p| p < 1e-6 || (p - expect).abs() < 1e-3 * expect),
        "{:?}",
        first.collect::<Vec<_>>()
    );
    for (field, h) in [
        ("hold_anchors.worlds", HoldAnchors { worlds: 0, ..HoldAnchors::default() }),
        ("hold_anchors.steps", HoldAnchors { steps: 65, ..HoldAnchors::default() }),
        ("hold_anchors.every", HoldAnchors { every: 9, ..HoldAnchors::default() }),
        ("hold_anchors.dead_zone_rad", HoldAnchors { dead_zone_rad: -0.1, ..HoldAnchors::default() }),
    ] {
        cfg.hold_anchors = h;
        let e = cfg.validate().unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
    // The default is not written, so existing environment files stay as they are.
    assert!(!toml::to_string(&trinav_nav::presets::preset("paper-nomap-mix").unwrap().env)
        .unwrap()
        .contains("hold_anchors"));
}

/// The `sensing` teacher is `mpc+shield+fence`: driven by its own labels, it commands
/// what that planner commands when it flies the episode itself (noise on).
#[test]
fn the_sensing_teacher_is_mpc_behind_the_shield_and_the_fence() {
    use trinav_nav::{Teacher, TeacherConfig, TeacherKnowledge};
    use trinav_planners::{Geofence, GeofenceConfig, Mpc, MpcConfig, Rect, Shield, ShieldConfig};
    use trinav_sim::{Level, Sim, SimOptions, Suite, SuiteSize};
    let sc = Suite::Paper.cell(SuiteSize::S5, Level::High, 3);
    let opts = SimOptions { seed: 5, ..SimOptions::default() };
    let w = &sc.workspace;
    let ws = Rect { x_min: w.x_min, x_max: w.x_max, y_min: w.y_min, y_max: w.y_max };
    let mpc = Mpc::new(MpcConfig::default()).unwrap();
    let mut planner =
        Geofence::new(GeofenceConfig::default(), ws, Shield::new(ShieldConfig::default(), mpc).unwrap())
            .unwrap();
    let mut sim = Sim::new(&sc, 0, &opts).unwrap();
    let flown = trinav_sim::run_episode(&mut sim, &mut planner).unwrap();
    let want: Vec<f64> = flown.records.iter().map(|r| r.r_cmd).collect();
    let mut teacher =
        Teacher::new(&TeacherConfig { knows: TeacherKnowledge::Sensing, ..Default::default() }).unwrap();
    let mut sim = Sim::new(&sc, 0, &opts).unwrap();
    teacher.reset(&sim);
    let (lo, hi) = (sc.vehicle.r_min, sc.vehicle.r_max);
    let mut got = Vec::new();
    while sim.termination().is_none() {
        let r = teacher.action(&sim);
        got.push(r);
        sim.step(r).unwrap();
        teacher.after_step(r.clamp(lo, hi), &sim);
    }
    assert!(want.len() > 20, "{} steps", want.len());
    assert_eq!(got, want);
}

/// The `tracked` teacher is `track-search`: driven by its own labels, it commands what that
/// planner commands when it flies the episode itself (noise on, movers about); driven by
/// another controller it still takes in every step's readings.
#[test]
fn the_tracked_teacher_is_track_search() {
    use trinav_nav::{Teacher, TeacherConfig, TeacherKnowledge};
    use trinav_planners::TrackSearch;
    use trinav_sim::{Level, Sim, SimOptions, Suite, SuiteSize};
    let sc = Suite::Paper.cell(SuiteSize::S5, Level::High, 3);
    let opts = SimOptions { seed: 5, ..SimOptions::default() };
    let mut planner = TrackSearch::new(Default::default()).unwrap();
    let mut sim = Sim::new(&sc, 0, &opts).unwrap();
    let flown = trinav_sim::run_episode(&mut sim, &mut planner).unwrap();
    let want: Vec<f64> = flown.records.iter().map(|r| r.r_cmd).collect();
    let mut teacher =
        Teacher::new(&TeacherConfig { knows: TeacherKnowledge::Tracked, ..Default::default() }).unwrap();
    let (lo, hi) = (sc.vehicle.r_min, sc.vehicle.r_max);
    let fly = |teacher: &mut Teacher, drive: &dyn Fn(usize, f64) -> f64| {
        let mut sim = Sim::new(&sc, 0, &opts).unwrap();
        teacher.reset(&sim);
        let mut labels = Vec::new();
        while sim.termination().is_none() {
            let label = teacher.action(&sim);
            labels.push(label);
            let r = drive(labels.len() - 1, label);
            sim.step(r).unwrap();
            teacher.after_step(r.clamp(lo, hi), &sim);
        }
        labels
    };
    let got = fly(&mut teacher, &|_, label| label);
    assert!(want.len() > 20, "{} steps", want.len());
    assert_eq!(got, want);
    // A second episode starts afresh: the same labels again.
    assert_eq!(fly(&mut teacher, &|_, label| label), want);
    // Driven by a student that turns the other way, the labels differ from its own flight.
    let other = fly(&mut teacher, &|k, _| if k < 10 { -0.8 } else { 0.8 });
    assert_ne!(other[..other.len().min(want.len())], want[..other.len().min(want.len())]);
    // Its settings are validated with the teacher's and named by their path.
    let mut cfg = TeacherConfig { knows: TeacherKnowledge::Tracked, ..Default::default() };
    cfg.track_search.tracker.particles = 2;
    assert_eq!(Teacher::new(&cfg).unwrap_err().field, "teacher.track_search.tracker.particles");
    // Default settings are not written, so existing environment files stay as they are.
    let text = toml::to_string(&TeacherConfig::default()).unwrap();
    assert!(!text.contains("track_search"), "{text}");
}

#[test]
fn command_latency_is_drawn_per_episode_within_its_range() {
    use rand::SeedableRng;
    use trinav_nav::env::{randomize, sample_world};
    use trinav_nav::Randomization;
    let world = trinav_nav::WorldDistribution::Lab;
    let r = Randomization { command_latency_s: Some((0.02, 0.1)), ..Default::default() };
    let mut drawn = Vec::new();
    for seed in 0..40u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut s, target) = sample_world(&world, &mut rng);
        assert_eq!(s.vehicle.command_latency_s, 0.0, "the lab rooms have no latency of their own");
        randomize(&mut s, target, &r, &mut rng);
        let l = s.vehicle.command_latency_s;
        assert!((0.02..=0.1).contains(&l), "latency {l}");
        trinav_sim::Sim::new(&s, target, &Default::default()).unwrap();
        drawn.push(l);
    }
    // Spread over the range, not one value.
    let (lo, hi) = drawn.iter().fold((1.0f64, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(lo < 0.04 && hi > 0.08, "drawn from [{lo}, {hi}]");
    let mut cfg = NavEnvConfig::default();
    cfg.randomization.command_latency_s = Some((0.1, 0.05));
    let e = NavEnv::new(cfg.clone()).err().unwrap();
    assert_eq!(e.field, "randomization.command_latency_s");
    cfg.randomization.command_latency_s = Some((0.0, 1.5));
    assert!(NavEnv::new(cfg).err().unwrap().to_string().contains("[0, 1]"));
}

#[test]
fn side_wall_curriculum_puts_a_wall_beside_the_start() {
    use rand::SeedableRng;
    use trinav_nav::env::{randomize, sample_world};
    use trinav_nav::{Randomization, SideWall};
    use trinav_sim::ObstacleSpec;
    let world = trinav_nav::WorldDistribution::Lab;
    let on =
        Randomization { side_wall: Some(SideWall { prob: 1.0, ..Default::default() }), ..Default::default() };
    let (mut placed, mut left) = (0, 0);
    for seed in 0..60u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (base, target) = sample_world(&world, &mut rng);
        let mut s = base.clone();
        randomize(&mut s, target, &on, &mut rng);
        if s.obstacles.len() == base.obstacles.len() {
            continue;
        }
        placed += 1;
        let ObstacleSpec::Wall { x1, y1, x2, y2, thickness } = *s.obstacles.last().unwrap() else {
            panic!("the side wall is a wall")
        };
        assert_eq!(thickness, 0.1);
        // Parallel to the start heading, its surface 0.1-0.3 m to one side.
        let (hx, hy) = (s.start.yaw.cos(), s.start.yaw.sin());
        let (dx, dy) = (x2 - x1, y2 - y1);
        let len = dx.hypot(dy);
        assert!((dx * hy - dy * hx).abs() / len < 1e-9, "not parallel");
        assert!((0.8 - 1e-9..=1.7 + 1e-9).contains(&len), "length {len} (0.6-1.5 ahead, 0.2 behind)");
        let lateral = -(x1 - s.start.x) * hy + (y1 - s.start.y) * hx;
        let surface = lateral.abs() - 0.05;
        assert!((0.1 - 1e-9..=0.3 + 1e-9).contains(&surface), "surface at {surface}");
        if lateral > 0.0 {
            left += 1;
        }
        trinav_sim::Sim::new(&s, target, &Default::default()).unwrap();
    }
    // Refused only where it would pass over the target (lab targets are 1-1.6 m ahead).
    assert!(placed >= 40, "placed in {placed} of 60");
    assert!(left > 10 && left < placed - 10, "left in {left} of {placed}");
    let mut cfg = NavEnvConfig::default();
    cfg.randomization.side_wall = Some(SideWall { lateral_m: (0.05, 0.2), ..Default::default() });
    assert_eq!(NavEnv::new(cfg.clone()).err().unwrap().field, "randomization.side_wall.lateral_m");
    cfg.randomization.side_wall = Some(SideWall { length_m: (0.0, 1.0), ..Default::default() });
    assert_eq!(NavEnv::new(cfg).err().unwrap().field, "randomization.side_wall.length_m");
    let toml = "[randomization]\nside_wall = { prob = 0.5 }\n";
    let cfg: NavEnvConfig = toml::from_str(toml).unwrap();
    assert_eq!(cfg.randomization.side_wall.unwrap().lateral_m, (0.1, 0.3));
}

/// A recurrent actor flies the same through the learned planner as in the training env,
/// and the planner's reset starts each episode from a fresh state: the same episode twice
/// gives the same commands.
#[test]
fn recurrent_policy_has_parity_and_restarts_each_episode() {
    let ppo = PpoConfig { recurrent: Some(trinav_ppo::Recurrent { hidden: 4, seq_len: 8 }), ..small_ppo() };
    let cfg = NavEnvConfig { signed_bearing: true, map_with_ranges: true, ..NavEnvConfig::default() };
    let obs = parity_with(cfg.clone(), &ppo, "same-obs-recurrent");
    assert!(obs.len() > 5);
    let dir = tempdir("recurrent-restart");
    checkpoint_with(&cfg, &ppo, &dir);
    let policy = Policy::load(&dir).unwrap();
    assert!(policy.is_recurrent());
    let beams = Beam::default_three();
    let mut lp = LearnedPlanner::from_policy(policy, "p", &beams, 4.0, None).unwrap();
    let mut run = || {
        let mut env = NavEnv::new(cfg.clone()).unwrap();
        let mut o = vec![0.0; env.obs_dim()];
        env.reset(5, &mut o);
        let ws = env.sim().unwrap().scenario().workspace;
        lp.set_workspace_diagonal(ws.width().hypot(ws.height()));
        lp.reset();
        let mut out = Vec::new();
        for _ in 0..40 {
            let r = lp.plan(&env.sim().unwrap().planner_input());
            out.push(r);
            if env.step(&[r as f32], &mut o).done() {
                break;
            }
        }
        out
    };
    let first = run();
    assert_eq!(first, run());
}
