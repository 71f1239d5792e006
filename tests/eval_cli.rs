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

#[test]
fn simulate_as_eval_replays_the_episode_of_an_eval_row() {
    let out = std::env::temp_dir().join(format!("trinav-eval-cli-replay-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(BIN)
        .args(["eval", "--methods", "mpc", "--suite", "paper", "--sizes", "5", "--levels", "high"])
        .args(["--layouts", "3", "--targets", "2", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    let mut differs = false;
    for row in &rows {
        let sim = |extra: &[&str]| {
            let o = Command::new(BIN)
                .args(["simulate", "--suite", "paper", "--size", "5", "--level", "high", "--planner", "mpc"])
                .args(["--seed", row[col("layout_seed")], "--target", row[col("target")], "--json"])
                .args(extra)
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
        };
        let v = sim(&["--as-eval"]);
        assert_eq!(v["termination"], row[col("outcome")], "{row:?}");
        assert_eq!(v["steps"].as_u64().unwrap().to_string(), row[col("steps")], "{row:?}");
        let path: f64 = row[col("path_length")].parse().unwrap();
        assert_eq!(v["path_length_m"].as_f64().unwrap(), path, "{row:?}");
        differs |= sim(&[])["path_length_m"].as_f64().unwrap() != path;
    }
    assert!(differs, "without --as-eval the noise is --seed's, and some episode shows it");
    let o = Command::new(BIN).args(["simulate", "--lab", "--as-eval"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--as-eval needs"));
}
