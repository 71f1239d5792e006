//! `trinav train` as a user runs it: what it reports about the steps it trained, and a
//! resume that keeps the run's own seed and settings.

use std::path::PathBuf;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_trinav");

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trinav-train-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn train(args: &[&str]) -> Output {
    Command::new(BIN).arg("train").args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn steps_are_reported_as_trained_and_a_resume_keeps_its_seed() {
    let d = out_dir("resume");
    let ds = d.to_str().unwrap();
    let common = ["--preset", "pendulum", "--eval-freq", "0", "--no-progress", "--out", ds];
    // 4 envs x 256 steps per update: 3,000 asked is 3,072 trained, and the output says so.
    let o = train(&[&common[..], &["--steps", "3000", "--seed", "3"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("trained 3072 steps in"), "{}", text(&o));
    assert!(text(&o).contains("(3000 asked; training runs whole updates of 1024 steps)"), "{}", text(&o));
    let ck = d.join("checkpoints/last");
    let resume = ["--resume", ck.to_str().unwrap(), "--steps", "5120"];
    // Another seed cannot change a resumed run.
    let o = train(&[&common[..], &resume[..], &["--seed", "4"]].concat());
    assert!(!o.status.success());
    assert!(
        text(&o).contains("--seed 4 cannot change a resumed run") && text(&o).contains("seed 3"),
        "{}",
        text(&o)
    );
    // Nor can other PPO settings.
    let ppo = d.with_extension("ppo.toml");
    std::fs::write(&ppo, "n_epochs = 5\n").unwrap();
    let o = train(&[&common[..], &resume[..], &["--config", ppo.to_str().unwrap()]].concat());
    assert!(!o.status.success());
    assert!(text(&o).contains("--config cannot change a resumed run"), "{}", text(&o));
    let _ = std::fs::remove_file(&ppo);
    // Its own seed, or none, resumes; the output counts the new steps apart from the old.
    let o = train(&[&common[..], &resume[..], &["--seed", "3"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("trained 2048 steps after the 3072 of the checkpoint"), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&d);
}
