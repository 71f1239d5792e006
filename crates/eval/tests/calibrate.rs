//! `trinav calibrate`: parameter spaces, their errors, and the committed fit.

use std::path::{Path, PathBuf};
use trinav_eval::calibrate::{residuals, score, CellStats, Space};
use trinav_sim::{Level, Suite, SuiteSize};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn space(text: &str) -> anyhow::Result<Space> {
    let p = std::env::temp_dir().join(format!("trinav-space-{}-{}.toml", std::process::id(), text.len()));
    std::fs::write(&p, text).unwrap();
    Space::load(&p).and_then(|s| s.candidates().map(|_| s))
}

#[test]
fn the_shipped_paper_rules_are_a_candidate_of_the_committed_fit() {
    let cases = [
        ("paper-5.toml", Suite::PaperV1, SuiteSize::S5),
        ("paper-20.toml", Suite::PaperV1, SuiteSize::S20),
        ("paper-levels-5.toml", Suite::Paper, SuiteSize::S5),
        ("paper-levels-20.toml", Suite::Paper, SuiteSize::S20),
    ];
    for (file, suite, size) in cases {
        let s = Space::load(&repo().join("configs/calibrate").join(file)).unwrap();
        let want = suite.rules(size).unwrap();
        assert!(
            s.candidates().unwrap().iter().any(|c| c.rules == want),
            "{file} does not contain the {suite} rules of {size:?} = {want:?}"
        );
    }
    // Each level's field extent is the best of its own search, one level flown alone.
    for size in SuiteSize::ALL {
        let by_level = Suite::Paper.rules(size).unwrap().field_frac_by_level.unwrap();
        for (level, frac) in by_level.levels() {
            let file = format!("levels/{}-{level}.toml", size.metres());
            let s = Space::load(&repo().join("configs/calibrate").join(&file)).unwrap();
            assert_eq!(s.levels, vec![level], "{file}");
            assert!(
                s.candidates().unwrap().iter().any(|c| c.rules.field_frac == frac),
                "{file} has no {frac}"
            );
        }
    }
}

#[test]
fn a_level_listed_twice_or_none_is_refused() {
    let head = "size = 5\nbase = \"paper-v1\"\nlayouts = 2\n";
    let e = |levels: &str| {
        format!(
            "{:#}",
            space(&format!("{head}levels = {levels}\n[values]\nfield_frac = [0.9]\n")).unwrap_err()
        )
    };
    assert!(e("[]").contains("levels: at least one level"));
    assert!(e("[\"high\", \"high\"]").contains("levels: `high` is listed twice"));
    let ok = space(&format!("{head}levels = [\"high\"]\n[values]\nfield_frac_by_level = [{{ low = 0.8, moderate = 0.9, high = 1.2 }}]\n"))
        .unwrap();
    let c = ok.candidates().unwrap();
    assert_eq!(c[0].key, "field_frac_by_level={high=1.2 low=0.8 moderate=0.9}");
    let x = format!(
        "{:#}",
        space(&format!(
            "{head}[values]\nfield_frac_by_level = [{{ low = 0.8, moderate = 0.9, high = 1.4 }}]\n"
        ))
        .unwrap_err()
    );
    assert!(x.contains("field_frac_by_level.high") && x.contains("(0, 1.295]"), "{x}");
}

#[test]
fn the_cartesian_product_is_searched() {
    let s = space("size = 5\nbase = \"dense\"\nlayouts = 1\n[values]\ntarget_ring = [0.8, 0.85]\ntarget_arc = [0.25, 0.5, 1.0]\n")
        .unwrap();
    let c = s.candidates().unwrap();
    assert_eq!(c.len(), 6);
    assert!(c.iter().any(|c| c.rules.target_ring == 0.85 && c.rules.target_arc == 0.25));
    assert_eq!(c[0].key, "target_arc=0.25, target_ring=0.8");
}

#[test]
fn bad_spaces_are_refused_by_name() {
    let e = |t: &str| format!("{:#}", space(t).unwrap_err());
    let head = "size = 5\nbase = \"dense\"\nlayouts = 2\n";
    assert!(e(&format!("{head}[values]\n")).contains("parameter space is empty"));
    assert!(e(&format!("{head}[values]\ntarget_ring = []\n")).contains("parameter space is empty"));
    let x = e(&format!("{head}[values]\nring = [0.8]\n"));
    assert!(x.contains("values.ring") && x.contains("target_ring"), "{x}");
    let x = e(&format!("{head}[values]\ntarget_ring = [1.5]\n"));
    assert!(x.contains("target_ring") && x.contains("(0, 1]"), "{x}");
    let x = e("size = 7\nbase = \"dense\"\nlayouts = 2\n[values]\ntarget_ring = [0.8]\n");
    assert!(x.contains("size: 7"), "{x}");
    let x = e("size = 5\nbase = \"sparse\"\nlayouts = 2\n[values]\ntarget_ring = [0.8]\n");
    assert!(x.contains("sparse"), "{x}");
}

#[test]
fn residuals_follow_the_paper_rows_and_tolerances() {
    let cell = |level, path: Option<(f64, f64)>, clearance: Option<(f64, f64)>| CellStats {
        method: "mpc".into(),
        level,
        episodes: 10,
        successes: 10,
        path_length: path,
        clearance,
    };
    // The paper's MPC, 5 x 5: path 2.44 ± 0.32 (none), clearance 1.66 / 1.26 / 1.19.
    let cells = [
        cell(Level::None, Some((2.44, 0.32)), None),
        cell(Level::Low, Some((2.5, 0.3)), Some((1.66, 0.3))),
        cell(Level::Moderate, Some((2.5, 0.3)), Some((1.26, 0.1))),
        cell(Level::High, Some((2.5, 0.3)), Some((1.19 * 0.85, 0.1))),
    ];
    let r = residuals(trinav_sim::SuiteSize::S5, &cells, "mpc");
    assert_eq!(r.len(), 5);
    assert_eq!(r.iter().filter(|x| x.ok()).count(), 4);
    let high = r.iter().find(|x| x.level == Level::High).unwrap();
    assert!((high.rel() + 0.15).abs() < 1e-9 && !high.ok());
    assert!((score(&r) - 1.5f64.powi(2)).abs() < 1e-9);
    assert!(residuals(trinav_sim::SuiteSize::S5, &cells, "dwa").is_empty(), "the paper has no DWA row");
    assert_eq!(score(&[]), f64::INFINITY);
}
