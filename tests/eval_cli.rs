//! `trinav eval` with stderr redirected, as in a log file or CI: progress comes as plain
//! lines from the start (no bar, which only a terminal can show), and `--quiet` silences it.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_trinav");

fn eval(name: &str, extra: &[&str]) -> (bool, String) {
    let out = std::env::temp_dir().join(format!("trinav-eval-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(BIN)
        .args(["eval", "--methods", "goal", "--sizes", "5,20", "--levels", "low", "--layouts", "2"])
        .args(["--targets", "2", "--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&out);
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn redirected_progress_is_plain_lines_from_the_start() {
    let (ok, err) = eval("plain", &[]);
    assert!(ok, "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.first(), Some(&"eval: 8 episodes to run"), "{err}");
    // A line at each tenth of the work (a 20 x 20 m episode weighs four 5 x 5 m ones).
    let periodic =
        lines.iter().filter(|l| l.contains("/8 episodes (") && l.contains("% of the work)")).count();
    assert!((2..=8).contains(&periodic), "{err}");
    assert!(lines.iter().any(|l| l.contains("elapsed, about") && l.ends_with("left")), "{err}");
    assert!(lines.last().is_some_and(|l| l.starts_with("eval: 8 episodes in ")), "{err}");
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "no terminal control in a log: {err:?}");
}

#[test]
fn quiet_prints_no_progress() {
    let (ok, err) = eval("quiet", &["--quiet"]);
    assert!(ok, "{err}");
    assert!(!err.contains("episodes"), "{err}");
}
