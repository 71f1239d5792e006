//! Per-cell summaries of evaluated episodes, as CSV and as a Markdown table in the
//! paper's layout.
//!
//! Conventions: success rate with its 95 % Wilson interval over all episodes; plan time and
//! clearance averaged over all episodes; path length, smoothness and energy over the
//! successful episodes only (a collision after 3 steps would otherwise read as a short,
//! smooth, cheap path). Clearance is to obstacle centres (the paper's convention); the
//! surface convention is reported beside it.

use crate::metrics::{mean_std, wilson, Interval, Z95};
use crate::runner::{level_rank, EpisodeRow, World};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;
use trinav_sim::{Level, SuiteSize, Termination};

/// A collision whose obstacle a beam first returned from fewer than this many control
/// steps (1 s) before contact counts as late: at 0.5 m/s and 1 rad/s (turning radius
/// 0.5 m) moving 0.27 m aside (cylinder 0.2 m + body 0.07 m) takes a 63 deg arc, 1.1 s.
pub const LATE_WARNING_STEPS: usize = 10;

/// What a summary row groups: a suite cell (every layout of it) or a scenario file (every
/// repeat of it).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub enum Cell {
    /// A suite cell.
    Suite {
        /// World size.
        size: SuiteSize,
        /// Congestion level.
        level: Level,
    },
    /// A scenario file, by its path as given.
    File(String),
}

impl Cell {
    /// The cell of an episode's world.
    pub fn of(world: &World) -> Self {
        match world {
            World::Suite { size, level, .. } => Cell::Suite { size: *size, level: *level },
            World::File { scenario, .. } => Cell::File(scenario.clone()),
        }
    }

    /// Whether this is the suite cell (`size`, `level`).
    pub fn is_suite(&self, size: SuiteSize, level: Level) -> bool {
        *self == Cell::Suite { size, level }
    }

    /// The suite size, or `None` for a scenario file.
    pub fn size(&self) -> Option<SuiteSize> {
        match self {
            Cell::Suite { size, .. } => Some(*size),
            Cell::File(_) => None,
        }
    }

    fn order_key(&self) -> (u8, u32, usize, &str) {
        match self {
            Cell::Suite { size, level } => (0, size.metres(), level_rank(*level), ""),
            Cell::File(f) => (1, 0, 0, f.as_str()),
        }
    }
}

/// One (method, cell) summary.
#[derive(Debug, Clone, Serialize)]
pub struct CellSummary {
    /// Method.
    pub method: String,
    /// The suite cell or scenario file.
    pub cell: Cell,
    /// Episodes.
    pub episodes: usize,
    /// Successes.
    pub successes: usize,
    /// Success rate and 95 % Wilson interval (fractions).
    pub success: Interval,
    /// Collisions.
    pub collisions: usize,
    /// Collisions with a moving obstacle.
    pub collisions_moving: usize,
    /// Collisions with an obstacle first returned by a beam less than
    /// [`LATE_WARNING_STEPS`] steps before contact, or never.
    pub collisions_late: usize,
    /// Exits.
    pub exits: usize,
    /// Timeouts.
    pub timeouts: usize,
    /// Mean planning time per step (ms).
    pub plan_time_ms: f64,
    /// Path length mean, std (m), successful episodes.
    pub path_length: Option<(f64, f64)>,
    /// Centre clearance mean, std (m).
    pub clearance: Option<(f64, f64)>,
    /// Surface clearance mean, std (m).
    pub clearance_surface: Option<(f64, f64)>,
    /// Smoothness mean, std (rad), successful episodes.
    pub smoothness: Option<(f64, f64)>,
    /// Energy mean, std (J), successful episodes.
    pub energy_j: Option<(f64, f64)>,
    /// Success fraction of each layout of a suite cell (over its targets), ascending;
    /// empty for scenario files.
    pub layout_success: Vec<f64>,
}

impl CellSummary {
    /// The `q`-quantile (q in [0, 1]) of the per-layout success fractions, by linear
    /// interpolation between order statistics; `None` without layouts.
    pub fn layout_quantile(&self, q: f64) -> Option<f64> {
        let v = &self.layout_success;
        if v.is_empty() {
            return None;
        }
        let x = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
        let (i, f) = (x.floor() as usize, x.fract());
        Some(if i + 1 < v.len() { v[i] + f * (v[i + 1] - v[i]) } else { v[i] })
    }

    /// Where a success rate `pct` (%) falls among the layouts: the percentage of layouts
    /// below it, ties counted half (mid-rank); `None` without layouts.
    pub fn layout_percentile(&self, pct: f64) -> Option<f64> {
        let v = &self.layout_success;
        if v.is_empty() {
            return None;
        }
        let x = pct / 100.0;
        let below = v.iter().filter(|&&s| s < x - 1e-12).count() as f64;
        let equal = v.iter().filter(|&&s| (s - x).abs() <= 1e-12).count() as f64;
        Some(100.0 * (below + 0.5 * equal) / v.len() as f64)
    }
}

/// Per-layout success fractions of a group of rows, ascending (suite rows only).
fn layout_success(rows: &[&EpisodeRow]) -> Vec<f64> {
    let mut by_layout: BTreeMap<u64, (usize, usize)> = BTreeMap::new();
    for r in rows {
        if let Some((_, _, layout)) = r.instance.suite_cell() {
            let e = by_layout.entry(layout).or_default();
            e.0 += usize::from(r.outcome == Termination::Success);
            e.1 += 1;
        }
    }
    let mut v: Vec<f64> = by_layout.values().map(|&(k, n)| k as f64 / n as f64).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The paper's success rate (%) of a method in a suite cell, where the paper has one.
pub fn paper_success(method: &str, size: SuiteSize, level: Level) -> Option<f64> {
    let m = crate::reproduce::tables::paper_method(method)?;
    crate::paper::env_row(m, size, level).map(|r| r.metrics.success_pct)
}

/// Groups rows by (cell, method) and summarises each group: suite cells first (by size,
/// then level), then scenario files (by path); method order follows `method_order`
/// (methods not listed come after, alphabetically).
pub fn summarise(rows: &[EpisodeRow], method_order: &[String]) -> Vec<CellSummary> {
    let rank = |m: &str| method_order.iter().position(|x| x == m).unwrap_or(usize::MAX);
    // (cell order, method rank, method) -> (cell, rows)
    type Key = ((u8, u32, usize, String), usize, String);
    let mut groups: BTreeMap<Key, (Cell, Vec<&EpisodeRow>)> = BTreeMap::new();
    for r in rows {
        let cell = Cell::of(&r.instance.world);
        let (a, b, c, d) = cell.order_key();
        let key = ((a, b, c, d.to_string()), rank(&r.method), r.method.clone());
        groups.entry(key).or_insert_with(|| (cell, Vec::new())).1.push(r);
    }
    groups
        .into_iter()
        .map(|((_, _, method), (cell, rs))| {
            let n = rs.len();
            let count = |o: Termination| rs.iter().filter(|r| r.outcome == o).count();
            let ok: Vec<&&EpisodeRow> = rs.iter().filter(|r| r.outcome == Termination::Success).collect();
            let succ = ok.len();
            let col = |f: &dyn Fn(&EpisodeRow) -> Option<f64>, only_ok: bool| {
                let v: Vec<f64> = if only_ok {
                    ok.iter().filter_map(|r| f(r)).collect()
                } else {
                    rs.iter().filter_map(|r| f(r)).collect()
                };
                mean_std(&v)
            };
            CellSummary {
                method,
                cell,
                episodes: n,
                successes: succ,
                success: wilson(succ, n, Z95),
                collisions: count(Termination::Collision),
                collisions_moving: rs
                    .iter()
                    .filter(|r| r.contact.is_some_and(|c| c.kind == trinav_sim::ObstacleKind::Moving))
                    .count(),
                collisions_late: rs
                    .iter()
                    .filter(|r| {
                        r.contact.is_some_and(|c| c.warning_steps.is_none_or(|w| w < LATE_WARNING_STEPS))
                    })
                    .count(),
                exits: count(Termination::Exit),
                timeouts: count(Termination::Timeout),
                plan_time_ms: rs.iter().map(|r| r.plan_time_ms).sum::<f64>() / n.max(1) as f64,
                path_length: col(&|r| Some(r.path_length), true),
                clearance: col(&|r| r.clearance, false),
                clearance_surface: col(&|r| r.clearance_surface, false),
                smoothness: col(&|r| Some(r.smoothness), true),
                energy_j: col(&|r| Some(r.energy_j), true),
                layout_success: layout_success(&rs),
            }
        })
        .collect()
}

fn pm(v: Option<(f64, f64)>, digits: usize) -> String {
    match v {
        Some((m, s)) => format!("{m:.digits$} ± {s:.digits$}"),
        None => "N/A".into(),
    }
}

/// The summary CSV: one row per (method, cell). Suite cells fill `size` and `level`,
/// scenario files `scenario` (the others are empty).
pub fn to_csv(cells: &[CellSummary]) -> String {
    let mut s = String::from(
        "method,size,level,episodes,successes,success_rate,success_lo95,success_hi95,collisions,exits,timeouts,plan_time_ms,path_length_mean,path_length_std,clearance_mean,clearance_std,clearance_surface_mean,clearance_surface_std,smoothness_mean,smoothness_std,energy_j_mean,energy_j_std,collisions_moving,collisions_late,scenario\n",
    );
    let f = |v: Option<(f64, f64)>| match v {
        Some((m, sd)) => format!("{m},{sd}"),
        None => ",".into(),
    };
    for c in cells {
        let (size, level, file) = match &c.cell {
            Cell::Suite { size, level } => (size.to_string(), level.to_string(), String::new()),
            Cell::File(name) => (String::new(), String::new(), name.clone()),
        };
        let _ = writeln!(
            s,
            "{},{size},{level},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{file}",
            c.method,
            c.episodes,
            c.successes,
            c.success.estimate,
            c.success.lo,
            c.success.hi,
            c.collisions,
            c.exits,
            c.timeouts,
            c.plan_time_ms,
            f(c.path_length),
            f(c.clearance),
            f(c.clearance_surface),
            f(c.smoothness),
            f(c.energy_j),
            c.collisions_moving,
            c.collisions_late
        );
    }
    s
}

/// Paper reference numbers for one cell: success %, plan time (ms).
pub type PaperLookup<'a> = &'a dyn Fn(&str, SuiteSize, Level) -> Option<f64>;

/// One Markdown table row: `first` (level or scenario), then the method's figures, with a
/// paper column when `paper` is `Some`.
fn markdown_row(s: &mut String, first: &str, c: &CellSummary, paper: Option<String>) {
    let paper = paper.map(|p| format!(" {p} |")).unwrap_or_default();
    let _ = writeln!(
        s,
        "| {first} | {} | {:.1} [{:.1}, {:.1}] |{paper} {:.4} | {} | {} | {} | {} | {} |",
        c.method,
        100.0 * c.success.estimate,
        100.0 * c.success.lo,
        100.0 * c.success.hi,
        c.plan_time_ms,
        pm(c.path_length, 2),
        pm(c.clearance, 2),
        pm(c.smoothness, 2),
        pm(c.energy_j, 1),
        c.episodes
    );
}

/// A Markdown table in the paper's layout (one block per size), with the paper's success
/// rate beside ours when `paper` knows it; scenario files follow in a block of their own.
pub fn to_markdown(cells: &[CellSummary], paper: Option<PaperLookup<'_>>) -> String {
    let mut s = String::new();
    let mut sizes: Vec<SuiteSize> = cells.iter().filter_map(|c| c.cell.size()).collect();
    sizes.dedup();
    for size in sizes {
        let _ = writeln!(s, "\n#### {size} x {size} m\n");
        let _ = writeln!(
            s,
            "| Env | Method | Success % [95 % CI] | Paper % | Plan time (ms) | Path length (m) | Clearance (m) | Smoothness | Energy (J) | n |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for c in cells {
            let Cell::Suite { size: cs, level } = c.cell else { continue };
            if cs != size {
                continue;
            }
            let paper_cell = paper
                .and_then(|p| p(&c.method, size, level))
                .map(|v| format!("{v:.0}"))
                .unwrap_or("–".into());
            markdown_row(&mut s, &level.to_string(), c, Some(paper_cell));
        }
    }
    if cells.iter().any(|c| !c.layout_success.is_empty()) {
        s.push_str(&layouts_markdown(cells, paper));
    }
    if cells.iter().any(|c| matches!(c.cell, Cell::File(_))) {
        let _ = writeln!(s, "\n#### Scenario files\n");
        let _ = writeln!(
            s,
            "| Scenario | Method | Success % [95 % CI] | Plan time (ms) | Path length (m) | Clearance (m) | Smoothness | Energy (J) | n |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        for c in cells {
            if let Cell::File(name) = &c.cell {
                markdown_row(&mut s, name, c, None);
            }
        }
    }
    s.push_str(&failures_markdown(cells));
    s
}

/// Success per layout: for every suite cell, the 10th percentile, median and 90th
/// percentile over layouts of the layout's success rate (over its targets), beside the
/// mean, and where the paper's figure (when `paper` has one) falls among our layouts.
pub fn layouts_markdown(cells: &[CellSummary], paper: Option<PaperLookup<'_>>) -> String {
    let mut s = String::from(
        "\n#### Success per layout\n\nEach layout's success rate over its targets; p10 / median / p90 over the \
         layouts of the cell. `Paper at` is the percentage of our layouts whose success lies below the paper's \
         figure (ties count half): near 50 the paper's rate is a typical layout of ours, near 100 it is better \
         than almost every one.\n\n\
         | Size | Env | Method | Layouts | Mean % | p10 % | Median % | p90 % | Paper % | Paper at |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cells {
        let Cell::Suite { size, level } = c.cell else { continue };
        let q = |x: f64| c.layout_quantile(x).map_or("–".to_string(), |v| format!("{:.0}", 100.0 * v));
        let p = paper.and_then(|f| f(&c.method, size, level));
        let at = p.and_then(|p| c.layout_percentile(p)).map_or("–".to_string(), |v| format!("p{v:.0}"));
        let _ = writeln!(
            s,
            "| {size} | {level} | {} | {} | {:.1} | {} | {} | {} | {} | {at} |",
            c.method,
            c.layout_success.len(),
            100.0 * c.success.estimate,
            q(0.1),
            q(0.5),
            q(0.9),
            p.map_or("–".to_string(), |v| format!("{v:.0}"))
        );
    }
    s
}

/// How the episodes that did not succeed ended, per cell: collisions split by what was hit
/// (moving or static obstacle) and by the warning the beams gave.
pub fn failures_markdown(cells: &[CellSummary]) -> String {
    let mut s = String::from(
        "\n#### Failures\n\nA late collision is with an obstacle that no beam returned from until less than 1 s before \
         contact (the time a full-rate turn needs to move 0.27 m aside), or never.\n\n\
         | Size | Env | Method | Collisions | with moving | late | Exits | Timeouts | n |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cells {
        let (size, env) = match &c.cell {
            Cell::Suite { size, level } => (size.to_string(), level.to_string()),
            Cell::File(name) => ("file".to_string(), name.clone()),
        };
        let _ = writeln!(
            s,
            "| {size} | {env} | {} | {} | {} | {} | {} | {} | {} |",
            c.method, c.collisions, c.collisions_moving, c.collisions_late, c.exits, c.timeouts, c.episodes
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(method: &str, outcome: &str, len: f64) -> EpisodeRow {
        EpisodeRow {
            method: method.into(),
            instance: crate::runner::Instance::suite(
                trinav_sim::Suite::Paper,
                SuiteSize::S5,
                Level::High,
                0,
                0,
            ),
            outcome: outcome.parse().unwrap(),
            steps: 10,
            path_length: len,
            clearance: Some(1.0),
            clearance_surface: Some(0.8),
            smoothness: 0.5,
            plan_time_ms: 0.01,
            energy_j: 40.0,
            contact: None,
        }
    }

    #[test]
    fn success_only_path_length_and_interval() {
        let rows = vec![row("a", "success", 2.0), row("a", "success", 4.0), row("a", "collision", 0.1)];
        let cells = summarise(&rows, &["a".into()]);
        assert_eq!(cells.len(), 1);
        let c = &cells[0];
        assert_eq!((c.episodes, c.successes, c.collisions), (3, 2, 1));
        assert_eq!(c.path_length, Some((3.0, 1.0)));
        assert!((c.success.estimate - 2.0 / 3.0).abs() < 1e-12);
        let md = to_markdown(&cells, None);
        assert!(md.contains("| high | a | 66.7"), "{md}");
        let csv = to_csv(&cells);
        assert_eq!(csv.lines().count(), 2);
        assert_eq!(
            csv.lines().nth(1).unwrap().split(',').count(),
            csv.lines().next().unwrap().split(',').count()
        );
    }

    #[test]
    fn per_layout_success_quantiles_and_where_the_paper_falls() {
        // Ten layouts of four targets: layout k succeeds on min(k, 4) targets, so the
        // per-layout rates are 0, .25, .5, .75 and six times 1.
        let mut rows = Vec::new();
        for layout in 0..10u64 {
            for t in 0..4usize {
                let mut r = row("mpc", if (t as u64) < layout { "success" } else { "collision" }, 1.0);
                r.instance = crate::runner::Instance::suite(
                    trinav_sim::Suite::Paper,
                    SuiteSize::S5,
                    Level::High,
                    layout,
                    t,
                );
                rows.push(r);
            }
        }
        let c = &summarise(&rows, &["mpc".into()])[0];
        assert_eq!(c.layout_success, vec![0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
        assert_eq!(c.layout_quantile(0.5), Some(1.0));
        assert!((c.layout_quantile(0.1).unwrap() - 0.225).abs() < 1e-12);
        assert_eq!(c.layout_quantile(0.9), Some(1.0));
        // 90 %: four layouts below, none equal -> p40; 100 %: four below, six equal -> p70.
        assert_eq!(c.layout_percentile(90.0), Some(40.0));
        assert_eq!(c.layout_percentile(100.0), Some(70.0));
        let md = to_markdown(&summarise(&rows, &["mpc".into()]), Some(&paper_success));
        // The paper's MPC reaches 90 % in 5 x 5 high.
        assert!(md.contains("| 5 | high | mpc | 10 | 75.0 | 22 | 100 | 100 | 90 | p40 |"), "{md}");
    }

    #[test]
    fn method_order_respected() {
        let rows = vec![row("z", "success", 1.0), row("b", "success", 1.0)];
        let cells = summarise(&rows, &["z".into(), "b".into()]);
        assert_eq!(cells[0].method, "z");
    }
}
