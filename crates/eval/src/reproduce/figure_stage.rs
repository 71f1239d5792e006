//! Stage 5: the figures that are not charts of one stage: the suite's layouts, every
//! method's trajectory on one instance, the planner's grid map along a path, and the
//! training curves of the shipped policies.

use super::figures::{self, Figure};
use super::stage::Stages;
use crate::method::MethodId;
use crate::runner::{EpisodeRow, Files, Instance};
use std::collections::BTreeMap;
use std::time::Instant;
use trinav_planners::SShapeConfig;
use trinav_sim::{Level, Suite, SuiteSize, Termination};

/// The path-step panels, or why there are none.
#[derive(Debug, Clone)]
pub enum PathSteps {
    /// No shipped policy with a grid map.
    NoPolicy,
    /// Drawing failed (the reason is a note).
    Failed,
    /// Drawn with this method's policy.
    Drawn(MethodId, Vec<Figure>),
}

/// What the figure stage drew.
#[derive(Debug, Clone)]
pub struct FiguresReport {
    /// The layout seed of the suite figures.
    pub layout_seed: u64,
    /// One figure per suite cell; `None` when drawing failed (the reason is a note).
    pub layouts: Option<Vec<Figure>>,
    /// The overlaid trajectories and each method's outcome; `None` when drawing failed.
    pub trajectories: Option<(Figure, Vec<(String, String)>)>,
    /// The path-step panels.
    pub path_steps: PathSteps,
    /// Training curves of the shipped policies that have a `progress.csv`.
    pub curves: Vec<Figure>,
}

/// Draws the figures; each failure becomes a note.
pub fn run(st: &mut Stages<'_>, methods: &[String], env_rows: &[EpisodeRow]) -> FiguresReport {
    let t0 = Instant::now();
    let opts = st.opts;
    let fig_dir = opts.out.join("figures");
    let plan = &opts.plan;
    let layouts = figures::suite_layouts(&fig_dir, plan.suite, plan.first_layout)
        .map_err(|e| st.notes.push(format!("suite figure failed: {e:#}")))
        .ok();
    let inst = showcase_instance(env_rows, plan.suite, plan.first_layout);
    let trajectories = figures::trajectories(&fig_dir, &st.factory, methods, &inst)
        .map_err(|e| st.notes.push(format!("trajectory figure failed: {e:#}")))
        .ok();
    let path_steps = path_steps(st, &inst);
    let curves = training_curves(st);
    st.time("figures", t0);
    FiguresReport { layout_seed: plan.first_layout, layouts, trajectories, path_steps, curves }
}

/// The enhanced policy's grid map along its path on `inst` (the standard policy's when
/// only that one is shipped).
fn path_steps(st: &mut Stages<'_>, inst: &Instance) -> PathSteps {
    let choice = match (st.checkpoint(MethodId::PpoEnhanced), st.checkpoint(MethodId::PpoStandard)) {
        (Some(c), _) => Some((MethodId::PpoEnhanced, c, Some(SShapeConfig::default()))),
        (None, Some(c)) => Some((MethodId::PpoStandard, c, None)),
        _ => None,
    };
    let Some((method, ck, sshape)) = choice else { return PathSteps::NoPolicy };
    let fig_dir = st.opts.out.join("figures");
    let r = trinav_ppo::Policy::load(&ck)
        .map_err(anyhow::Error::from)
        .and_then(|p| super::factory::learned_planner(p, method.name(), &inst.scenario(&Files::new())?))
        .and_then(|lp| figures::path_steps(&fig_dir, lp, sshape, inst, 4));
    match r {
        Ok(figs) => PathSteps::Drawn(method, figs),
        Err(e) => {
            st.notes.push(format!("path-step figure failed: {e:#}"));
            PathSteps::Failed
        }
    }
}

/// The training curves of every shipped learned policy with a `progress.csv` beside it.
fn training_curves(st: &mut Stages<'_>) -> Vec<Figure> {
    let fig_dir = st.opts.out.join("figures");
    let mut curves = Vec::new();
    for p in MethodId::PAPER_LEARNED.iter().filter_map(|m| m.preset_name()) {
        let dir = st.opts.policies.join(p);
        let Some(csv) =
            [dir.join("progress.csv"), dir.join("../progress.csv")].into_iter().find(|c| c.is_file())
        else {
            continue;
        };
        match figures::training_curves(&csv, &fig_dir.join(format!("curves_{p}")), p) {
            Ok(f) => curves.push(f),
            Err(e) => st.notes.push(format!("training curves of {p} failed: {e:#}")),
        }
    }
    curves
}

/// The 20 x 20 high instance on which most methods succeeded (ties: the first), so the
/// trajectory figure shows paths rather than early collisions.
fn showcase_instance(rows: &[EpisodeRow], suite: Suite, first_layout: u64) -> Instance {
    let mut count: BTreeMap<(u64, usize), usize> = BTreeMap::new();
    for r in rows {
        if let Some((SuiteSize::S20, Level::High, layout_seed)) = r.instance.suite_cell() {
            *count.entry((layout_seed, r.instance.target)).or_default() +=
                usize::from(r.outcome == Termination::Success);
        }
    }
    let best = count.iter().max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0))).map(|(k, _)| *k);
    let (layout_seed, target) = best.unwrap_or((first_layout, 0));
    Instance::suite(suite, SuiteSize::S20, Level::High, layout_seed, target)
}
