//! Stage 1: the environment comparison (`tab:env_comparison_5`, `tab:env_comparison_20`)
//! on the plan's suite, its figures, and the same methods on the dense suite.

use super::figures::{self, Figure};
use super::stage::Stages;
use crate::method::MethodId;
use crate::runner::{EpisodeRow, Instance};
use crate::summary::{summarise, to_csv, CellSummary};
use anyhow::Result;
use trinav_sim::{Suite, SuiteSize};
use trinav_viz::bars::Whisker;

/// What the environment comparison produced.
#[derive(Debug, Clone, Default)]
pub struct EnvReport {
    /// The methods evaluated, in table order (the plan's, without learned methods that
    /// have no shipped checkpoint).
    pub methods: Vec<String>,
    /// Every episode on the plan's suite.
    pub rows: Vec<EpisodeRow>,
    /// Per-cell summaries on the plan's suite.
    pub cells: Vec<CellSummary>,
    /// The success and energy bars of each world size (empty without figures).
    pub figures: Vec<(SuiteSize, Vec<Figure>)>,
    /// Per-cell summaries on the dense suite, when that second table ran.
    pub dense: Option<Vec<CellSummary>>,
}

/// Runs the environment comparison.
pub fn run(st: &mut Stages<'_>) -> Result<EnvReport> {
    let opts = st.opts;
    let (plan, out) = (&opts.plan, &opts.out);
    let (available, unavailable): (Vec<MethodId>, Vec<MethodId>) =
        plan.env_methods.iter().partition(|m| !m.is_learned() || st.checkpoint(**m).is_some());
    if !unavailable.is_empty() {
        st.notes.push(format!(
            "No shipped checkpoint under `{}` for {}: those rows are missing from the environment tables.",
            opts.policies.display(),
            unavailable.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    let mut r =
        EnvReport { methods: available.iter().map(MethodId::to_string).collect(), ..Default::default() };
    let insts = suite_instances(st, plan.suite);
    if !r.methods.is_empty() && !insts.is_empty() {
        r.rows = st.eval("environment comparison", &out.join("env"), &r.methods, &insts)?;
        r.cells = summarise(&r.rows, &r.methods);
    }
    trinav_core::io::write_atomic(&out.join("env").join("summary.csv"), to_csv(&r.cells).as_bytes()).ok();
    if plan.figures {
        for &size in &plan.env_sizes {
            let figs = bars(st, size, &r);
            r.figures.push((size, figs));
        }
    }
    if plan.dense_env && plan.suite != Suite::Dense && !r.methods.is_empty() {
        let dir = out.join("env-dense");
        let insts = suite_instances(st, Suite::Dense);
        let rows = st.eval("environment comparison, dense suite", &dir, &r.methods, &insts)?;
        let cells = summarise(&rows, &r.methods);
        trinav_core::io::write_atomic(&dir.join("summary.csv"), to_csv(&cells).as_bytes())?;
        r.dense = Some(cells);
    }
    Ok(r)
}

fn suite_instances(st: &Stages<'_>, suite: Suite) -> Vec<Instance> {
    let plan = &st.opts.plan;
    plan.env_sizes
        .iter()
        .flat_map(|&s| plan.env_levels.iter().flat_map(move |&l| plan.cell_instances_in(suite, s, l)))
        .collect()
}

/// The success and energy bars of one world size; a failed figure becomes a note.
fn bars(st: &mut Stages<'_>, size: SuiteSize, r: &EnvReport) -> Vec<Figure> {
    let fig_dir = st.opts.out.join("figures");
    let success = figures::method_bars(
        &fig_dir.join(format!("success_{size}")),
        &format!("Success rate, {size} x {size} m (95 % Wilson interval)"),
        "success (%)",
        size,
        &r.cells,
        &r.methods,
        &|c| {
            Some((
                100.0 * c.success.estimate,
                Whisker { low: 100.0 * c.success.lo, high: 100.0 * c.success.hi },
            ))
        },
        Some(105.0),
    );
    let energy = figures::method_bars(
        &fig_dir.join(format!("energy_{size}")),
        &format!("Energy per successful episode, {size} x {size} m (mean ± std)"),
        "energy (J)",
        size,
        &r.cells,
        &r.methods,
        &|c| c.energy_j.map(|(m, s)| (m, Whisker::symmetric(m, s))),
        None,
    );
    let mut figs = Vec::new();
    for f in [success, energy] {
        match f {
            Ok(Some(f)) => figs.push(f),
            Ok(None) => {}
            Err(e) => st.notes.push(format!("figure failed: {e:#}")),
        }
    }
    figs
}
