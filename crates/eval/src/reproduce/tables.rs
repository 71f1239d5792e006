//! Markdown tables of the reproduction report: our numbers beside the paper's, and plain
//! verdicts where they differ.

use crate::method::MethodId;
use crate::metrics::Interval;
use crate::paper::{self, LabelledTable, MeanStd, Metrics};
use crate::summary::{Cell, CellSummary};
use std::fmt::Write;
use trinav_sim::{Level, SuiteSize};

/// `12.3 ± 4.5` or `N/A`.
pub fn pm(v: Option<(f64, f64)>, digits: usize) -> String {
    match v {
        Some((m, s)) => format!("{m:.digits$} ± {s:.digits$}"),
        None => "N/A".into(),
    }
}

fn ppm(v: Option<MeanStd>, digits: usize) -> String {
    pm(v.map(|m| (m.mean, m.std)), digits)
}

/// `87.5 [80.1, 92.3]` (percent).
pub fn pct_ci(i: &Interval) -> String {
    format!("{:.1} [{:.1}, {:.1}]", 100.0 * i.estimate, 100.0 * i.lo, 100.0 * i.hi)
}

/// How our success interval relates to the paper's rate.
pub fn verdict(ours: &Interval, paper_pct: f64) -> &'static str {
    let p = paper_pct / 100.0;
    if p < ours.lo - 1e-12 {
        "ours higher"
    } else if p > ours.hi + 1e-12 {
        "ours lower"
    } else {
        "consistent"
    }
}

/// The paper's method of one of our method names, if the paper has it.
pub fn paper_method(method: &str) -> Option<MethodId> {
    MethodId::of(method).filter(|m| m.in_paper())
}

/// The two-value cell `ours / paper`.
fn pair(ours: String, paper: Option<String>) -> String {
    match paper {
        Some(p) => format!("{ours} / {p}"),
        None => ours,
    }
}

/// One environment-comparison block (one world size): every (level, method) cell we ran,
/// with the paper's row beside it where the paper has one.
pub fn env_table(size: SuiteSize, cells: &[CellSummary], method_order: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| Env | Method | Success % [95 % CI] | Paper % | Verdict | Plan time ms (ours / paper) | Path length m (ours / paper) | Clearance m (ours / paper) | Smoothness rad (ours / paper) | Energy J | n |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for level in Level::ALL {
        for m in method_order {
            let Some(c) = cells.iter().find(|c| c.cell.is_suite(size, level) && &c.method == m) else {
                continue;
            };
            let prow = paper_method(m).and_then(|pm_| paper::env_row(pm_, size, level));
            let pmet = prow.map(|r| r.metrics);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                level,
                MethodId::table_name_of(m),
                pct_ci(&c.success),
                pmet.map(|p| format!("{:.0}", p.success_pct)).unwrap_or("–".into()),
                pmet.map(|p| verdict(&c.success, p.success_pct)).unwrap_or("–"),
                pair(format!("{:.4}", c.plan_time_ms), pmet.map(|p| format!("{:.2}", p.plan_time_ms))),
                pair(pm(c.path_length, 2), pmet.map(|p| ppm(Some(p.path_length_m), 2))),
                pair(pm(c.clearance, 2), pmet.map(|p| ppm(p.clearance_m, 2))),
                pair(pm(c.smoothness, 2), pmet.map(|p| ppm(Some(p.smoothness), 2))),
                pm(c.energy_j, 1),
                c.episodes
            );
        }
    }
    s
}

/// One row of an ablation-style table: the paper's row and ours (if evaluated).
#[derive(Debug, Clone)]
pub struct AblationLine<'a> {
    /// The paper's parameter label.
    pub param_label: &'static str,
    /// The paper's default row.
    pub is_default: bool,
    /// The paper's numbers.
    pub paper: Metrics,
    /// Our summary, if evaluated.
    pub ours: Option<&'a CellSummary>,
    /// Where our checkpoint came from (or why there is none).
    pub source: String,
}

/// An ablation table beside the paper's; with `energy` the energy column is shown.
pub fn ablation_table(t: &LabelledTable, lines: &[AblationLine<'_>], energy: bool) -> String {
    let mut s = String::new();
    let e_head = if energy { " Energy J (ours / paper) |" } else { "" };
    let e_sep = if energy { "---|" } else { "" };
    let _ = writeln!(
        s,
        "| {} | Success % [95 % CI] | Paper % | Verdict | Plan time ms (ours / paper) | Path length m (ours / paper) | Clearance m (ours / paper) | Smoothness rad (ours / paper) |{e_head} n | Checkpoint |",
        t.param_name
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|{e_sep}---|---|");
    for l in lines {
        let p = &l.paper;
        let label =
            if l.is_default { format!("**{}** (default)", l.param_label) } else { l.param_label.to_string() };
        let e_cell = |c: Option<&CellSummary>| {
            if energy {
                let ours = c.map(|c| pm(c.energy_j, 1)).unwrap_or("–".into());
                format!(" {} |", pair(ours, Some(ppm(p.energy_j, 2))))
            } else {
                String::new()
            }
        };
        match l.ours {
            Some(c) => {
                let _ = writeln!(
                    s,
                    "| {label} | {} | {:.0} | {} | {} | {} | {} | {} |{} {} | {} |",
                    pct_ci(&c.success),
                    p.success_pct,
                    verdict(&c.success, p.success_pct),
                    pair(format!("{:.4}", c.plan_time_ms), Some(format!("{:.2}", p.plan_time_ms))),
                    pair(pm(c.path_length, 2), Some(ppm(Some(p.path_length_m), 2))),
                    pair(pm(c.clearance, 2), Some(ppm(p.clearance_m, 2))),
                    pair(pm(c.smoothness, 2), Some(ppm(Some(p.smoothness), 2))),
                    e_cell(Some(c)),
                    c.episodes,
                    l.source
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "| {label} | not evaluated | {:.0} | – | – / {:.2} | – / {} | – / {} | – / {} |{} 0 | {} |",
                    p.success_pct,
                    p.plan_time_ms,
                    ppm(Some(p.path_length_m), 2),
                    ppm(p.clearance_m, 2),
                    ppm(Some(p.smoothness), 2),
                    e_cell(None),
                    l.source
                );
            }
        }
    }
    s
}

/// The paper's ordering claim of a table: is the paper's best row also our best? Returns a
/// sentence.
pub fn best_row_sentence(lines: &[AblationLine<'_>]) -> String {
    // The first of equal maxima (`max_by` would return the last).
    let paper_best = lines
        .iter()
        .fold(None::<&AblationLine<'_>>, |b, l| match b {
            Some(b) if b.paper.success_pct >= l.paper.success_pct => Some(b),
            _ => Some(l),
        })
        .map(|l| l.param_label);
    let ours: Vec<&AblationLine<'_>> = lines.iter().filter(|l| l.ours.is_some()).collect();
    let our_best = ours
        .iter()
        .max_by(|a, b| a.ours.unwrap().success.estimate.total_cmp(&b.ours.unwrap().success.estimate))
        .map(|l| l.param_label);
    let interval_of =
        |label: &str| lines.iter().find(|l| l.param_label == label).and_then(|l| l.ours).map(|c| c.success);
    match (paper_best, our_best) {
        (Some(p), Some(o)) if ours.len() == lines.len() && p == o => {
            format!("The paper's best row ({p}) is also our best.")
        }
        (Some(p), Some(o)) if ours.len() == lines.len() => {
            let (ip, io) = (interval_of(p), interval_of(o));
            let overlap = matches!((ip, io), (Some(a), Some(b)) if a.hi >= b.lo && b.hi >= a.lo);
            if overlap {
                format!("The paper's best row is {p}, ours is {o}, but their intervals overlap: not a significant difference.")
            } else {
                format!("**Differs:** the paper's best row is {p}, ours is {o} (intervals separated).")
            }
        }
        (Some(p), _) => format!(
            "The paper's best row is {p}; only {} of {} rows were evaluated here, so the ordering is not checked.",
            ours.len(),
            lines.len()
        ),
        _ => String::new(),
    }
}

/// Sentences listing the cells where the paper's success rate lies outside our interval.
pub fn env_differences(size: SuiteSize, cells: &[CellSummary]) -> Vec<String> {
    let mut v = Vec::new();
    for c in cells {
        let Cell::Suite { size: cs, level } = c.cell else { continue };
        if cs != size {
            continue;
        }
        let Some(r) = paper_method(&c.method).and_then(|m| paper::env_row(m, size, level)) else {
            continue;
        };
        let verdict = verdict(&c.success, r.metrics.success_pct);
        if verdict != "consistent" {
            v.push(format!(
                "{} x {} {}, {}: ours {:.1} % [{:.1}, {:.1}] vs the paper's {:.0} % ({verdict}).",
                size,
                size,
                level,
                MethodId::table_name_of(&c.method),
                100.0 * c.success.estimate,
                100.0 * c.success.lo,
                100.0 * c.success.hi,
                r.metrics.success_pct
            ));
        }
    }
    v
}

/// The paper's headline ranking claims at the high level, checked on our numbers.
pub fn ranking_claims(size: SuiteSize, cells: &[CellSummary]) -> Vec<String> {
    let get = |m: &str| cells.iter().find(|c| c.cell.is_suite(size, Level::High) && c.method == m);
    let mut v = Vec::new();
    let pairs = [
        ("ppo-enhanced", "ppo-standard", "the enhanced method beats the standard one"),
        ("ppo-standard", "ppo-nomap", "the grid map beats no map"),
        ("ppo-enhanced", "mpc", "the enhanced method beats MPC"),
    ];
    for (a, b, claim) in pairs {
        let (Some(ca), Some(cb)) = (get(a), get(b)) else { continue };
        let pa =
            paper_method(a).and_then(|m| paper::env_row(m, size, Level::High)).map(|r| r.metrics.success_pct);
        let pb =
            paper_method(b).and_then(|m| paper::env_row(m, size, Level::High)).map(|r| r.metrics.success_pct);
        let (Some(pa), Some(pb)) = (pa, pb) else { continue };
        let paper_holds = pa > pb;
        let ours_holds = ca.success.estimate > cb.success.estimate;
        let separated = ca.success.lo > cb.success.hi || cb.success.lo > ca.success.hi;
        let ours_txt = format!(
            "{:.1} % vs {:.1} %{}",
            100.0 * ca.success.estimate,
            100.0 * cb.success.estimate,
            if separated { "" } else { ", intervals overlap" }
        );
        let head =
            format!("{size} x {size} high, \"{claim}\": paper {pa:.0} % vs {pb:.0} %; ours {ours_txt}");
        let s = match (paper_holds == ours_holds, separated) {
            (true, true) => format!("{head}: confirmed."),
            (true, false) => format!("{head}: same direction, not significant at this sample size."),
            (false, false) => format!("**Not confirmed:** {head}."),
            (false, true) => format!("**Differs:** {head}: the opposite holds."),
        };
        v.push(s);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{wilson, Z95};

    fn cell(method: &str, size: SuiteSize, level: Level, k: usize, n: usize) -> CellSummary {
        CellSummary {
            method: method.into(),
            cell: Cell::Suite { size, level },
            episodes: n,
            successes: k,
            success: wilson(k, n, Z95),
            collisions: n - k,
            collisions_moving: 0,
            collisions_late: 0,
            exits: 0,
            timeouts: 0,
            plan_time_ms: 0.25,
            path_length: Some((9.0, 1.0)),
            clearance: Some((1.5, 0.2)),
            clearance_surface: Some((1.3, 0.2)),
            smoothness: Some((4.0, 2.0)),
            energy_j: Some((300.0, 10.0)),
            layout_success: Vec::new(),
        }
    }

    #[test]
    fn verdicts() {
        let i = wilson(50, 100, Z95);
        assert_eq!(verdict(&i, 50.0), "consistent");
        assert_eq!(verdict(&i, 90.0), "ours lower");
        assert_eq!(verdict(&i, 10.0), "ours higher");
        // At 100 % the interval's upper end is exactly 1: the paper's 100 % is consistent.
        assert_eq!(verdict(&wilson(16, 16, Z95), 100.0), "consistent");
    }

    #[test]
    fn env_table_beside_paper() {
        let cells = vec![
            cell("ppo-standard", SuiteSize::S20, Level::High, 8, 16),
            cell("apf", SuiteSize::S20, Level::High, 4, 16),
        ];
        let order = vec!["ppo-standard".to_string(), "apf".to_string()];
        let md = env_table(SuiteSize::S20, &cells, &order);
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4, "{md}");
        assert!(lines[2].starts_with("| high | PPO-WithMap-NoSshape | 50.0 ["), "{md}");
        assert!(lines[2].contains("| 79 | ours lower |"), "{md}");
        assert!(lines[2].contains("9.00 ± 1.00 / 9.41 ± 1.14"), "{md}");
        assert!(lines[3].contains("| APF |") && lines[3].contains("| – | – |"), "{md}");
        let cols = lines[0].matches('|').count();
        assert!(lines.iter().all(|l| l.matches('|').count() == cols), "{md}");
        let d = env_differences(SuiteSize::S20, &cells);
        assert_eq!(d.len(), 1);
        assert!(d[0].contains("ours lower"));
    }

    #[test]
    fn ablation_table_rows_and_missing() {
        let t = paper::ablation_table("tab:sigma_ablation").unwrap();
        let c = cell("abl:default", SuiteSize::S20, Level::Moderate, 15, 16);
        let lines: Vec<AblationLine<'_>> = t
            .rows
            .iter()
            .map(|r| AblationLine {
                param_label: r.param_label,
                is_default: r.is_default,
                paper: r.metrics,
                ours: r.is_default.then_some(&c),
                source: "x".into(),
            })
            .collect();
        let md = ablation_table(&t, &lines, false);
        assert_eq!(md.lines().count(), 5, "{md}");
        assert!(md.contains("**16** (default) | 93.8 ["), "{md}");
        assert!(md.contains("| 2 | not evaluated | 77 |"), "{md}");
        let cols = md.lines().next().unwrap().matches('|').count();
        assert!(md.lines().all(|l| l.matches('|').count() == cols), "{md}");
        assert!(best_row_sentence(&lines).contains("only 1 of 3"));
        let e = ablation_table(&paper::ablation_table("tab:energy_comparison_A").unwrap(), &lines[..1], true);
        assert!(e.contains("Energy J"));
    }

    #[test]
    fn ranking() {
        let cells = vec![
            cell("ppo-enhanced", SuiteSize::S5, Level::High, 10, 16),
            cell("ppo-standard", SuiteSize::S5, Level::High, 12, 16),
        ];
        let v = ranking_claims(SuiteSize::S5, &cells);
        assert_eq!(v.len(), 1);
        assert!(v[0].starts_with("**Not confirmed:**"), "{v:?}");
        let cells = vec![
            cell("ppo-enhanced", SuiteSize::S5, Level::High, 2, 60),
            cell("ppo-standard", SuiteSize::S5, Level::High, 58, 60),
        ];
        assert!(ranking_claims(SuiteSize::S5, &cells)[0].starts_with("**Differs:**"));
    }
}
