//! Stage 2: the grid-map and reward ablations. Every variant's checkpoint is found or
//! trained ([`ablation::resolve`]), and every one that has a checkpoint is evaluated in
//! the paper's ablation setting.

use super::ablation::{self, AblationId, Source, Variant};
use super::factory::Alias;
use super::stage::Stages;
use crate::method::MethodId;
use crate::summary::{summarise, CellSummary};
use anyhow::Result;
use std::collections::BTreeMap;
use std::time::Instant;

/// What the ablation stage produced.
#[derive(Debug, Clone)]
pub struct AblationReport {
    /// Every row of the trained ablation tables, in the paper's order.
    pub variants: Vec<Variant>,
    /// Where each checkpoint came from (or why there is none).
    pub sources: BTreeMap<AblationId, Source>,
    /// Per-checkpoint summaries (method [`AblationId::method`]).
    pub cells: Vec<CellSummary>,
    /// Episodes per row.
    pub instances: usize,
}

impl AblationReport {
    /// Our summary of a checkpoint, if it was evaluated.
    pub fn cell(&self, id: &AblationId) -> Option<&CellSummary> {
        let m = id.method();
        self.cells.iter().find(|c| c.method == m)
    }

    /// Checkpoints with no source.
    pub fn missing(&self) -> usize {
        self.sources.values().filter(|s| matches!(s, Source::Missing(_))).count()
    }
}

/// Resolves, trains where needed, and evaluates every ablation checkpoint.
pub fn run(st: &mut Stages<'_>) -> Result<AblationReport> {
    let opts = st.opts;
    let plan = &opts.plan;
    let setting = *crate::paper::ABLATION_SETTING;
    let insts = match setting {
        crate::paper::Setting::Sim { size, level, .. } => plan.cell_instances(size, level),
        _ => unreachable!("the ablations are measured in a suite cell"),
    };
    let cache = opts.out.join("cache").join("ablations");
    let standard = st.checkpoint(MethodId::PpoStandard);
    let progress = st.progress;
    let log = |m: &str| progress.log(m);
    let t_train = Instant::now();
    let variants = ablation::variants();
    let mut sources = BTreeMap::new();
    for v in &variants {
        if !sources.contains_key(&v.id) {
            let s = ablation::resolve(v, standard.as_deref(), &opts.policies, &cache, &plan.train, &log);
            sources.insert(v.id.clone(), s);
        }
    }
    // Variants trained with another budget than the shipped policy are not comparable
    // with it: retrain the default configuration the same way.
    let long = ablation::base_preset().long_steps;
    let mismatch = sources
        .values()
        .any(|s| matches!(s, Source::Cached(_, r) | Source::Trained(_, r) if r.steps != long));
    if mismatch {
        let s = ablation::resolve_retrained_default(&opts.policies, &cache, &plan.train, &log);
        sources.insert(AblationId::Retrained, s);
    }
    if sources.values().any(|s| matches!(s, Source::Trained(..))) {
        st.time("ablation training", t_train);
    }
    let mut methods = Vec::new();
    for (id, s) in &sources {
        if let Some(ck) = s.checkpoint() {
            st.factory.alias(&id.method(), Alias { checkpoint: ck.to_path_buf(), sshape: None });
            methods.push(id.method());
        }
    }
    let mut cells = Vec::new();
    if !methods.is_empty() {
        let rows = st.eval("ablations", &opts.out.join("ablations"), &methods, &insts)?;
        cells = summarise(&rows, &methods);
    }
    Ok(AblationReport { variants, sources, cells, instances: insts.len() })
}
