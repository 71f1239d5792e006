//! `TrainRun`, the one way a run starts or resumes: what a resume refuses, what it keeps,
//! and the report of what was trained.

use std::path::PathBuf;

use trinav_nav::train::{TrainEnv, TrainError, TrainRun};
use trinav_ppo::PpoConfig;

fn tempdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trinav-train-run-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `paper-nomap` with a small rollout (64 steps per update) and no evaluation.
fn small_nav(out: &std::path::Path) -> TrainRun {
    let mut run = TrainRun::named("paper-nomap").unwrap();
    run.ppo = PpoConfig { n_envs: 1, n_steps: 64, batch_size: 32, n_epochs: 1, ..run.ppo };
    TrainRun { steps: Some(100), seed: Some(2), out_dir: Some(out.to_path_buf()), eval_freq: 0, ..run }
}

#[test]
fn a_resume_refuses_another_seed_ppo_settings_or_environment_and_keeps_its_own() {
    let out = tempdir("refuse");
    let report = small_nav(&out).start().unwrap().learn().unwrap();
    // 100 asked, whole updates of 64: 128 trained, and the report says why.
    assert_eq!(report.summary.total_timesteps, 128);
    let line = report.to_string();
    assert!(line.starts_with("trained 128 steps in "), "{line}");
    assert!(line.contains("128 in all (100 asked; training runs whole updates of 64 steps)"), "{line}");
    assert!(out.join("config.toml").is_file());
    let last = out.join("checkpoints/last");
    let resume = |run: TrainRun| TrainRun { resume: Some(last.clone()), steps: Some(192), ..run };

    let e = resume(TrainRun { seed: Some(3), ..small_nav(&out) }).start().err().unwrap();
    assert!(matches!(e, TrainError::SeedChanged { given: 3, stored: 2, .. }), "{e}");
    let mut other = small_nav(&out);
    other.ppo.ent_coef = 0.0;
    other.ppo_given = true;
    let e = resume(other).start().err().unwrap();
    assert!(matches!(e, TrainError::PpoChanged { .. }), "{e}");
    let mut signed = small_nav(&out);
    if let TrainEnv::Nav { env, .. } = &mut signed.env {
        env.signed_bearing = true;
    }
    let e = resume(signed).start().err().unwrap();
    assert!(e.to_string().contains("was trained for another environment"), "{e}");
    let e = resume(TrainRun::pendulum()).start().err().unwrap();
    assert!(matches!(e, TrainError::Resume { .. }), "{e}");
    // What the checkpoint's env_meta does not hold (worlds, randomisation, teacher) the
    // run's env.toml does: it is the whole environment, and a resume may not change it.
    let recorded: trinav_nav::NavEnvConfig =
        toml::from_str(&std::fs::read_to_string(out.join("env.toml")).unwrap()).unwrap();
    let TrainEnv::Nav { env: own, .. } = &small_nav(&out).env else { unreachable!() };
    assert_eq!(&recorded, own);
    let mut dropouts = small_nav(&out);
    if let TrainEnv::Nav { env, .. } = &mut dropouts.env {
        env.randomization.dropout_prob = Some(0.1);
    }
    let e = resume(dropouts).start().err().unwrap();
    assert!(matches!(e, TrainError::EnvConfigChanged { .. }), "{e}");
    assert!(e.to_string().contains("env.toml"), "{e}");

    // Its own seed and settings (given or not) resume, to the asked length.
    let same = TrainRun { ppo_given: true, ..small_nav(&out) };
    let report = resume(same).start().unwrap().learn().unwrap();
    assert!(report.to_string().starts_with("trained 64 steps after the 128 of the checkpoint"), "{report}");
    let unset = TrainRun { seed: None, steps: None, ..small_nav(&out) };
    let t = resume(unset).start().unwrap();
    assert_eq!((t.trainer().seed(), t.total_timesteps()), (2, 192));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_run_needs_a_step_and_one_writer_per_directory() {
    let out = tempdir("lock");
    let e = TrainRun { steps: Some(0), ..small_nav(&out) }.start().err().unwrap();
    assert!(matches!(e, TrainError::NoSteps), "{e}");
    let first = small_nav(&out).start().unwrap();
    let e = small_nav(&out).start().err().unwrap();
    assert!(matches!(e, TrainError::Lock(_)), "{e}");
    drop(first);
    assert!(small_nav(&out).start().is_ok());
    let _ = std::fs::remove_dir_all(&out);
}
