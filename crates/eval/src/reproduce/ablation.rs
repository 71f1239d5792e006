//! Grid-map and reward ablation variants: each is a [`NavEnvConfig`] change of the
//! `paper-standard` preset, trained with a documented seed and budget, its checkpoint
//! looked up first among the shipped policies (`<policies>/ablations/<id>/`), then in the
//! cache (`<out>/cache/ablations/<id>/`), and trained into the cache only when absent.

use crate::paper;
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use trinav_grid::Reduction;
use trinav_nav::presets::{preset, Preset};
use trinav_nav::{EnvMeta, NavEnvConfig};

/// Which checkpoint an ablation row is evaluated with. Its name (`sigma-2`, `default`,
/// `default-retrained`) is the directory under `<policies>/ablations/` and the cache, and
/// [`AblationId::method`] the method name in the stage's CSV.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum AblationId {
    /// The preset's own configuration: the shipped `paper-standard` policy.
    Default,
    /// The preset's configuration trained with the variants' seed and budget.
    Retrained,
    /// A changed configuration, named after the changed value (`sigma-2`, `op-max`).
    Variant(String),
}

impl AblationId {
    /// The name used for directories.
    pub fn name(&self) -> &str {
        match self {
            AblationId::Default => "default",
            AblationId::Retrained => "default-retrained",
            AblationId::Variant(id) => id,
        }
    }

    /// The method name of its rows in `ablations/episodes.csv`.
    pub fn method(&self) -> String {
        format!("abl:{}", self.name())
    }
}

impl std::fmt::Display for AblationId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Ordered by name, the order of the cache directories.
impl Ord for AblationId {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.name().cmp(other.name())
    }
}

impl PartialOrd for AblationId {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// One ablation variant.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Which checkpoint it is evaluated with.
    pub id: AblationId,
    /// LaTeX label of the paper table this row belongs to.
    pub table: &'static str,
    /// The row's parameter as the paper prints it.
    pub param_label: &'static str,
    /// The row whose configuration is the shipped `paper-standard` preset's (evaluated with
    /// the shipped policy): the paper's default row in every table (the preset uses the
    /// paper's grid).
    pub is_default: bool,
    /// The environment the variant trains in.
    pub env: NavEnvConfig,
}

/// The base preset every variant changes.
pub fn base_preset() -> Preset {
    preset("paper-standard").expect("built-in preset")
}

/// Every row of the paper's ablation tables that change the trained configuration (the
/// grid and reward ablations, [`tables`]), in the paper's order. Default rows all have id
/// [`AblationId::Default`].
pub fn variants() -> Vec<Variant> {
    let base = base_preset().env;
    let mut v = Vec::new();
    let mut push = |table: &'static str, label: &'static str, id: String, env: NavEnvConfig| {
        // Default = the shipped configuration, decided by value, not by the paper's flag.
        let is_default = env == base;
        let id = if is_default { AblationId::Default } else { AblationId::Variant(id) };
        v.push(Variant { id, table, param_label: label, is_default, env });
    };
    for r in paper::SIGMA_ABLATION.rows.iter() {
        let mut e = base.clone();
        e.grid.sigma_cells = r.param;
        push(&paper::SIGMA_ABLATION.info.label, &r.param_label, format!("sigma-{}", r.param), e);
    }
    for r in paper::RHO_ABLATION.rows.iter() {
        let mut e = base.clone();
        e.grid.rho = r.param;
        push(&paper::RHO_ABLATION.info.label, &r.param_label, format!("rho-{}", r.param), e);
    }
    for r in paper::COVERAGE_ABLATION.rows.iter() {
        let mut e = base.clone();
        e.grid.coverage_m = r.param;
        push(&paper::COVERAGE_ABLATION.info.label, &r.param_label, format!("coverage-{}", r.param), e);
    }
    for r in paper::RESOLUTION_ABLATION.rows.iter() {
        let mut e = base.clone();
        e.grid.n = r.param.n as usize;
        e.grid.sigma_cells = r.param.sigma;
        push(&paper::RESOLUTION_ABLATION.info.label, &r.param_label, format!("resolution-{}", r.param.n), e);
    }
    for r in paper::REDUCTION_SIZE_ABLATION.rows.iter() {
        let mut e = base.clone();
        e.grid.reduce_to = r.param as usize;
        push(&paper::REDUCTION_SIZE_ABLATION.info.label, &r.param_label, format!("reduce-{}", r.param), e);
    }
    for r in paper::REDUCTION_OPERATOR_ABLATION.rows.iter() {
        let mut e = base.clone();
        let name = match r.param {
            Reduction::Max => "max",
            Reduction::Mean => "mean",
        };
        e.grid.reduction = r.param;
        push(&paper::REDUCTION_OPERATOR_ABLATION.info.label, &r.param_label, format!("op-{name}"), e);
    }
    for r in paper::REWARD_ABLATION.rows.iter() {
        let mut e = base.clone();
        // The paper prints its default (1/3, 1/3, 1/3) as 0.33: keep the preset's exact thirds.
        if !r.is_default {
            e.reward.c1 = r.param.c1;
            e.reward.c2 = r.param.c2;
            e.reward.c3 = r.param.c3;
        }
        push(
            &paper::REWARD_ABLATION.info.label,
            &r.param_label,
            format!("reward-{}-{}-{}", r.param.c1, r.param.c2, r.param.c3),
            e,
        );
    }
    v
}

/// The paper tables whose rows are trained variants: those measured in the ablation
/// setting (the S-shape tables vary execution only).
pub fn tables() -> Vec<paper::LabelledTable> {
    paper::ablation_tables().into_iter().filter(|t| t.info.setting == *paper::ABLATION_SETTING).collect()
}

/// The distinct non-default variants (each trained once).
pub fn trainable_variants() -> Vec<Variant> {
    variants().into_iter().filter(|v| !v.is_default).collect()
}

/// What the cache records next to a checkpoint it trained (`variant.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantRecord {
    /// Variant id.
    pub id: String,
    /// The environment trained in.
    pub env: NavEnvConfig,
    /// Environment steps.
    pub steps: u64,
    /// Training seed.
    pub seed: u64,
    /// Wall time of the training (s).
    pub train_seconds: f64,
}

/// Where a variant's checkpoint came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The shipped `paper-standard` policy (default rows).
    ShippedStandard(PathBuf),
    /// A shipped ablation checkpoint.
    Shipped(PathBuf),
    /// A checkpoint trained earlier into the cache.
    Cached(PathBuf, VariantRecord),
    /// Trained in this run.
    Trained(PathBuf, VariantRecord),
    /// No checkpoint (training not allowed in this run, or failed).
    Missing(String),
}

impl Source {
    /// The checkpoint directory, if any.
    pub fn checkpoint(&self) -> Option<&Path> {
        match self {
            Source::ShippedStandard(p)
            | Source::Shipped(p)
            | Source::Cached(p, _)
            | Source::Trained(p, _) => Some(p),
            Source::Missing(_) => None,
        }
    }

    /// A short description for the report.
    pub fn describe(&self) -> String {
        match self {
            Source::ShippedStandard(_) => "shipped paper-standard".into(),
            Source::Shipped(_) => "shipped".into(),
            Source::Cached(_, r) => format!("cached ({} steps, seed {})", r.steps, r.seed),
            Source::Trained(_, r) => {
                format!("trained now ({} steps, seed {}, {:.0} s)", r.steps, r.seed, r.train_seconds)
            }
            Source::Missing(why) => format!("missing: {why}"),
        }
    }
}

/// A checkpoint directory inside `dir`: `dir` itself, else `dir/checkpoints/best`, else
/// `dir/checkpoints/last` (a budget below the evaluation interval writes no `best`).
pub fn checkpoint_in(dir: &Path) -> Option<PathBuf> {
    [dir.to_path_buf(), dir.join("checkpoints").join("best"), dir.join("checkpoints").join("last")]
        .into_iter()
        .find(|d| d.join("model.json").is_file() && d.join("model.safetensors").is_file())
}

/// Whether the checkpoint's stored environment description matches `env` (ignoring the
/// preset name).
pub fn meta_matches(checkpoint: &Path, env: &NavEnvConfig) -> Result<bool> {
    let policy = trinav_ppo::Policy::load(checkpoint)?;
    let Ok(mut stored) = EnvMeta::from_json(policy.env_meta()) else { return Ok(false) };
    let mut want = trinav_nav::train::env_meta(env, None).map_err(|e| anyhow::anyhow!("{e}"))?;
    stored.preset = None;
    want.preset = None;
    Ok(stored == want)
}

/// How to obtain missing checkpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrainPlan {
    /// Train variants without a shipped or cached checkpoint.
    pub train_missing: bool,
    /// Environment steps per variant.
    pub steps: u64,
    /// Training seed.
    pub seed: u64,
}

/// Finds (or trains) the checkpoint of a variant. `standard` is the shipped
/// `paper-standard` checkpoint (for default rows).
pub fn resolve(
    variant: &Variant,
    standard: Option<&Path>,
    policies: &Path,
    cache: &Path,
    plan: &TrainPlan,
    log: &dyn Fn(&str),
) -> Source {
    if variant.is_default {
        return match standard {
            Some(p) => Source::ShippedStandard(p.to_path_buf()),
            None => Source::Missing("no shipped paper-standard policy".into()),
        };
    }
    find_or_train(&variant.id, &variant.env, policies, cache, plan, log)
}

/// Finds (or trains) the preset's own configuration with the variants' budget
/// ([`AblationId::Retrained`]).
pub fn resolve_retrained_default(
    policies: &Path,
    cache: &Path,
    plan: &TrainPlan,
    log: &dyn Fn(&str),
) -> Source {
    find_or_train(&AblationId::Retrained, &base_preset().env, policies, cache, plan, log)
}

/// A shipped checkpoint of `id` trained for `env`, else a cached one, else (when the plan
/// allows) a new training into the cache.
fn find_or_train(
    id: &AblationId,
    env: &NavEnvConfig,
    policies: &Path,
    cache: &Path,
    plan: &TrainPlan,
    log: &dyn Fn(&str),
) -> Source {
    let shipped_dir = policies.join("ablations").join(id.name());
    if let Some(ck) = checkpoint_in(&shipped_dir) {
        match meta_matches(&ck, env) {
            Ok(true) => {
                // The reward weights are not part of env_meta: check a variant.json if shipped.
                let rec = read_record(&shipped_dir);
                if rec.as_ref().is_none_or(|r| &r.env == env) {
                    return Source::Shipped(ck);
                }
                log(&format!("shipped {} has another reward configuration; ignored", shipped_dir.display()));
            }
            Ok(false) => log(&format!("shipped {} was trained for another grid; ignored", ck.display())),
            Err(e) => log(&format!("shipped {}: {e:#}; ignored", ck.display())),
        }
    }
    let dir = cache.join(id.name());
    if let (Some(ck), Some(rec)) = (checkpoint_in(&dir), read_record(&dir)) {
        // Any finished training of the same environment is reused, whatever its budget.
        if &rec.env == env && matches!(meta_matches(&ck, env), Ok(true)) {
            return Source::Cached(ck, rec);
        }
    }
    if !plan.train_missing {
        return Source::Missing("no shipped or cached checkpoint, training disabled in this run".into());
    }
    match train(id, env, &dir, plan, log) {
        Ok((ck, rec)) => Source::Trained(ck, rec),
        Err(e) => Source::Missing(format!("training failed: {e:#}")),
    }
}

fn read_record(dir: &Path) -> Option<VariantRecord> {
    let s = std::fs::read_to_string(dir.join("variant.json")).ok()?;
    serde_json::from_str(&s).ok()
}

fn train(
    id: &AblationId,
    env: &NavEnvConfig,
    dir: &Path,
    plan: &TrainPlan,
    log: &dyn Fn(&str),
) -> Result<(PathBuf, VariantRecord)> {
    if dir.exists() {
        // A partial or mismatching earlier run: start over.
        std::fs::remove_dir_all(dir).with_context(|| format!("clearing {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir)?;
    let mut p = base_preset();
    p.env = env.clone();
    log(&format!("training ablation `{id}` ({} steps, seed {})", plan.steps, plan.seed));
    let t0 = std::time::Instant::now();
    trinav_nav::train::train_preset(&p, plan.steps, plan.seed, dir, None, false)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let rec = VariantRecord {
        id: id.name().to_string(),
        env: env.clone(),
        steps: plan.steps,
        seed: plan.seed,
        train_seconds: t0.elapsed().as_secs_f64(),
    };
    let ck = checkpoint_in(dir).context("training wrote no checkpoint")?;
    trinav_core::io::write_atomic(&dir.join("variant.json"), serde_json::to_string_pretty(&rec)?.as_bytes())?;
    Ok((ck, rec))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_cover_every_row_with_unique_ids() {
        let v = variants();
        let rows: usize = tables().iter().map(|t| t.rows.len()).sum();
        assert_eq!(v.len(), rows);
        let t = trainable_variants();
        assert_eq!(t.len(), 14, "{:?}", t.iter().map(|x| &x.id).collect::<Vec<_>>());
        let mut ids: Vec<_> = t.iter().map(|v| v.id.to_string()).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), 14);
        // Coverage: the shipped preset's 2 m (the paper's) is the default row; 1 and 4 m are trained.
        assert!(ids.iter().any(|i| i == "coverage-4") && !ids.iter().any(|i| i == "coverage-2"));
        let cov_default = v
            .iter()
            .find(|x| x.table == paper::COVERAGE_ABLATION.info.label && x.is_default)
            .expect("a default coverage row");
        assert_eq!(cov_default.env.grid.coverage_m, trinav_nav::presets::MAP_COVERAGE_M);
        for x in &t {
            assert!(x.env.validate().is_ok(), "{}", x.id);
            assert_ne!(x.env, base_preset().env, "{}", x.id);
        }
        for x in v.iter().filter(|v| v.is_default) {
            assert_eq!(x.id, AblationId::Default);
        }
    }

    #[test]
    fn missing_without_training() {
        let v = trainable_variants().remove(0);
        let tmp = std::env::temp_dir().join(format!("trinav-abl-{}", std::process::id()));
        let plan = TrainPlan { train_missing: false, steps: 10, seed: 1 };
        let s = resolve(&v, None, &tmp, &tmp.join("cache"), &plan, &|_| {});
        assert!(matches!(s, Source::Missing(_)));
    }

    #[test]
    fn trained_once_then_cached() {
        // A tiny budget (one PPO rollout): trains into the cache, then the same variant is
        // found there and never retrained.
        let v = trainable_variants().into_iter().find(|v| v.id.name() == "resolution-32").unwrap();
        let tmp = std::env::temp_dir().join(format!("trinav-abl-train-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        let plan = TrainPlan { train_missing: true, steps: 2048, seed: 3 };
        let cache = tmp.join("cache");
        let first = resolve(&v, None, &tmp.join("policies"), &cache, &plan, &|_| {});
        let Source::Trained(ck, rec) = &first else { panic!("expected a training, got {first:?}") };
        assert_eq!((rec.steps, rec.seed), (2048, 3));
        assert!(meta_matches(ck, &v.env).unwrap());
        let mtime = std::fs::metadata(ck.join("model.safetensors")).unwrap().modified().unwrap();
        let again = resolve(&v, None, &tmp.join("policies"), &cache, &plan, &|_| {});
        assert!(matches!(again, Source::Cached(..)), "{again:?}");
        assert_eq!(std::fs::metadata(ck.join("model.safetensors")).unwrap().modified().unwrap(), mtime);
        // Another variant's environment does not match this checkpoint.
        let other = trainable_variants().into_iter().find(|v| v.id.name() == "sigma-2").unwrap();
        assert!(!meta_matches(ck, &other.env).unwrap());
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
