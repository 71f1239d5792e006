//! `trinav reproduce`: every table of the paper regenerated and printed beside the paper's
//! numbers, with figures, into one Markdown report (`<out>/report.md`).
//!
//! Stages (each evaluation goes through the resumable runner with its own episodes CSV
//! under `<out>`, so an interrupted run resumes where it stopped):
//! 1. environment comparison (`<out>/env/episodes.csv`),
//! 2. grid and reward ablations (`<out>/ablations/episodes.csv`, checkpoints from
//!    `<policies>/ablations/<id>/`, else `<out>/cache/ablations/<id>/`, else trained),
//! 3. S-shape amplitude and frequency (`<out>/sshape/episodes.csv`),
//! 4. model efficiency (measured every run),
//! 5. figures (`<out>/figures/`).
//!
//! Each stage directory holds a manifest (crate::manifest) of what decided its episodes. A
//! method's rows are flown again when the files it reads changed (a retrained checkpoint);
//! any other difference (binary, suite rules, ...) is refused unless `restart` is set.

pub mod ablation;
pub mod efficiency;
pub mod factory;
pub mod figures;
pub mod tables;

use crate::manifest::{self, Manifest};
use crate::paper::{self, LabelledTable};
use crate::registry::{paper_name, Registry, LEARNED_METHODS};
use crate::runner::{instances, read_rows, run_eval, EpisodeRow, EvalSpec, Files, Instance};
use crate::summary::{summarise, to_csv, CellSummary};
use ablation::{Source, TrainPlan};
use anyhow::{Context, Result};
use factory::{Alias, ReproFactory};
use figures::Figure;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use trinav_nav::presets::{preset, PAPER_STEPS};
use trinav_planners::SShapeConfig;
use trinav_sim::{DynamicsKind, Level, Suite};
use trinav_viz::bars::Whisker;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Quick mode (fewer instances, no long training); only changes the report's wording.
    pub quick: bool,
    /// Suite of every stage (environment comparison, ablations, S-shape, figures).
    pub suite: Suite,
    /// Also run the environment comparison on the `dense` suite, as a second table.
    pub dense_env: bool,
    /// Environment comparison: world sizes (5, 20).
    pub env_sizes: Vec<u32>,
    /// Environment comparison: levels.
    pub env_levels: Vec<Level>,
    /// Environment comparison: methods (registry names).
    pub env_methods: Vec<String>,
    /// First layout seed of every stage.
    pub first_layout: u64,
    /// Layout seeds per cell.
    pub layouts: u64,
    /// Targets per layout (1..=4).
    pub targets: usize,
    /// Run the grid and reward ablations.
    pub ablations: bool,
    /// Training of ablation variants without a checkpoint.
    pub train: TrainPlan,
    /// Run the S-shape amplitude and frequency tables.
    pub sshape: bool,
    /// Measure the model-efficiency table.
    pub efficiency: bool,
    /// Timed `Policy::act` calls for the latency.
    pub latency_calls: usize,
    /// Draw the figures.
    pub figures: bool,
}

/// Id of the default configuration retrained with the variants' budget.
pub const RETRAINED_DEFAULT: &str = "default-retrained";

/// Every method of the environment comparison: the paper's five plus DWA, APF, oracle.
pub const ENV_METHODS: [&str; 8] =
    ["ppo-nomap", "ppo-nomap-sshape", "ppo-standard", "ppo-enhanced", "mpc", "dwa", "apf", "oracle"];

impl Plan {
    /// Quick mode: 24 layouts x 4 targets = 96 episodes per cell (95 % interval within
    /// about ±10 points); ablation variants without a checkpoint trained with the paper's
    /// 55,296 steps (about 13 s each here).
    pub fn quick() -> Self {
        Plan {
            quick: true,
            suite: Suite::Paper,
            dense_env: true,
            env_sizes: vec![5, 20],
            env_levels: Level::ALL.to_vec(),
            env_methods: ENV_METHODS.iter().map(|s| s.to_string()).collect(),
            first_layout: 0,
            layouts: 24,
            targets: 4,
            ablations: true,
            train: TrainPlan { train_missing: true, steps: PAPER_STEPS, seed: 1 },
            sshape: true,
            efficiency: true,
            latency_calls: 20_000,
            figures: true,
        }
    }

    /// Full run: 96 layouts x 4 targets per cell (Wilson half-width <= 5 points), missing
    /// ablation checkpoints trained with the preset's long budget.
    pub fn full() -> Self {
        let long = preset("paper-standard").map(|p| p.long_steps).unwrap_or(PAPER_STEPS);
        Plan {
            quick: false,
            layouts: 96,
            targets: 4,
            train: TrainPlan { train_missing: true, steps: long, seed: 1 },
            latency_calls: 200_000,
            ..Plan::quick()
        }
    }

    /// Instances of one cell.
    pub fn cell_instances(&self, size: u32, level: Level) -> Vec<Instance> {
        self.cell_instances_in(self.suite, size, level)
    }

    /// Instances of one cell of `suite`.
    pub fn cell_instances_in(&self, suite: Suite, size: u32, level: Level) -> Vec<Instance> {
        instances(suite, &[size], &[level], self.first_layout, self.layouts, self.targets)
    }
}

/// Where to run and what with.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output directory (report.md, figures/, per-stage CSVs, cache/).
    pub out: PathBuf,
    /// Shipped policies (`<preset>/` checkpoint dirs, optional `ablations/<id>/`).
    pub policies: PathBuf,
    /// Worker threads (None: all cores). Results do not depend on it.
    pub threads: Option<usize>,
    /// The plan.
    pub plan: Plan,
    /// The command line, printed in the report.
    pub command: String,
    /// Start every stage directory over instead of refusing results flown with other
    /// settings.
    pub restart: bool,
}

/// Progress reporting (the binary draws bars; tests stay silent).
pub trait Progress: Sync {
    /// A stage with `total` episodes starts.
    fn stage(&self, name: &str, total: u64);
    /// One episode finished.
    fn inc(&self);
    /// The stage ended.
    fn finish(&self);
    /// A message.
    fn log(&self, msg: &str);
}

/// No output.
pub struct Silent;

impl Progress for Silent {
    fn stage(&self, _: &str, _: u64) {}
    fn inc(&self) {}
    fn finish(&self) {}
    fn log(&self, _: &str) {}
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The report.
    pub report: PathBuf,
    /// Wall time (s).
    pub seconds: f64,
    /// Episodes run in this invocation (not taken from the CSVs).
    pub episodes_run: usize,
}

/// Wall time and episode counts of one stage.
#[derive(Debug, Clone, Default)]
struct StageTime {
    name: String,
    seconds: f64,
    episodes_total: usize,
    episodes_run: usize,
}

/// Runs `methods` on `insts` into `dir/episodes.csv`. Rows of a method whose sources
/// (checkpoint digests, S-shape setting) changed since they were flown are flown again;
/// any other difference from the directory's manifest is refused unless `restart`.
#[allow(clippy::too_many_arguments)]
fn eval_stage(
    name: &str,
    dir: &Path,
    methods: &[String],
    insts: &[Instance],
    factory: &ReproFactory<'_>,
    restart: bool,
    progress: &dyn Progress,
    times: &mut Vec<StageTime>,
) -> Result<Vec<EpisodeRow>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let csv = dir.join("episodes.csv");
    let spec = EvalSpec {
        methods: methods.to_vec(),
        instances: insts.to_vec(),
        files: Files::new(),
        dynamics: DynamicsKind::Kinematic,
        sensor_noise: true,
        command_latency_s: None,
    };
    let new = Manifest::of(&spec, factory)?;
    let manifest_path = dir.join(manifest::MANIFEST_FILE);
    if let (false, Some(mut old)) = (restart, manifest::read(&manifest_path)?) {
        let stale: Vec<String> = methods
            .iter()
            .filter(|m| old.methods.get(*m).is_some_and(|o| Some(o) != new.methods.get(*m)))
            .cloned()
            .collect();
        if !stale.is_empty() {
            progress.log(&format!("{name}: checkpoints changed for {stale:?}; re-evaluating them"));
            let mut s = EpisodeRow::header().to_string();
            for r in read_rows(&csv)?.iter().filter(|r| !stale.contains(&r.method)) {
                s.push_str(&r.to_line());
            }
            trinav_core::io::write_atomic(&csv, s.as_bytes())?;
            old.methods.retain(|m, _| !stale.contains(m));
            trinav_core::io::write_atomic(&manifest_path, serde_json::to_string_pretty(&old)?.as_bytes())?;
        }
    }
    manifest::claim(dir, &new, restart)?;
    let before = read_rows(&csv)?.len();
    let total = spec.methods.len() * spec.instances.len();
    let t0 = Instant::now();
    progress.stage(name, total as u64);
    let rows = run_eval(&spec, factory, &csv, &|| progress.inc())?;
    progress.finish();
    let after = read_rows(&csv)?.len();
    times.push(StageTime {
        name: name.into(),
        seconds: t0.elapsed().as_secs_f64(),
        episodes_total: total,
        episodes_run: after.saturating_sub(before),
    });
    Ok(rows)
}

fn rel(out: &Path, p: &Path) -> String {
    p.strip_prefix(out).unwrap_or(p).to_string_lossy().replace('\\', "/")
}

fn embed(s: &mut String, out: &Path, f: &Figure) {
    let _ = write!(s, "![{}]({})", f.caption, rel(out, &f.png));
    if let Some(svg) = &f.svg {
        let _ = write!(s, " ([SVG]({}))", rel(out, svg));
    }
    let _ = writeln!(s, "\n");
}

/// The learned methods whose shipped checkpoint exists: (method, checkpoint, S-shape).
fn shipped_learned(policies: &Path) -> Vec<(String, PathBuf, Option<SShapeConfig>)> {
    LEARNED_METHODS
        .iter()
        .filter_map(|(m, p)| {
            let ck = ablation::checkpoint_in(&policies.join(p))?;
            let sshape = preset(p).and_then(|p| p.execution_sshape);
            Some((m.to_string(), ck, sshape))
        })
        .collect()
}

/// Runs the plan and writes the report; returns its path.
pub fn run(opts: &Options, progress: &dyn Progress) -> Result<Outcome> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .context("thread pool")?;
    pool.install(|| run_inner(opts, progress))
}

fn run_inner(opts: &Options, progress: &dyn Progress) -> Result<Outcome> {
    let t_all = Instant::now();
    let plan = &opts.plan;
    let out = &opts.out;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let fig_dir = out.join("figures");
    std::fs::create_dir_all(&fig_dir)?;
    let registry = Registry::new(opts.policies.clone());
    let mut factory = ReproFactory::new(&registry);
    let learned = shipped_learned(&opts.policies);
    for (m, ck, s) in &learned {
        factory.alias(m, Alias { checkpoint: ck.clone(), sshape: *s });
    }
    let ck_of = |m: &str| learned.iter().find(|(x, _, _)| x == m).map(|(_, c, _)| c.clone());
    let mut times = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let mut report = String::new();

    // ---- 1. Environment comparison --------------------------------------------------
    let mut env_methods: Vec<String> = Vec::new();
    let mut unavailable = Vec::new();
    for m in &plan.env_methods {
        if LEARNED_METHODS.iter().any(|(x, _)| x == m) && ck_of(m).is_none() {
            unavailable.push(m.clone());
        } else {
            env_methods.push(m.clone());
        }
    }
    if !unavailable.is_empty() {
        notes.push(format!(
            "No shipped checkpoint under `{}` for {}: those rows are missing from the environment tables.",
            opts.policies.display(),
            unavailable.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    let env_insts: Vec<Instance> = plan
        .env_sizes
        .iter()
        .flat_map(|&s| plan.env_levels.iter().flat_map(move |&l| plan.cell_instances(s, l)))
        .collect();
    let method_order: Vec<String> = env_methods.clone();
    let mut env_rows: Vec<EpisodeRow> = Vec::new();
    let env_cells: Vec<CellSummary> = if env_methods.is_empty() || env_insts.is_empty() {
        Vec::new()
    } else {
        env_rows = eval_stage(
            "environment comparison",
            &out.join("env"),
            &env_methods,
            &env_insts,
            &factory,
            opts.restart,
            progress,
            &mut times,
        )?;
        summarise(&env_rows, &method_order)
    };
    trinav_core::io::write_atomic(&out.join("env").join("summary.csv"), to_csv(&env_cells).as_bytes()).ok();

    let _ = writeln!(report, "## 1. Environment comparison\n");
    let _ = writeln!(
        report,
        "Paper tables `tab:env_comparison_5` and `tab:env_comparison_20`: the paper's five methods \
         plus DWA, APF and an oracle that sees every obstacle (not in the paper). `Paper %` is the \
         paper's success rate; `Verdict` says whether it lies inside our 95 % Wilson interval. \
         Two-value cells are `ours / paper`. Plan time is the wall time of one planner call on this \
         machine (the paper's Webots/Python times are not comparable in absolute terms).\n"
    );
    for &size in &plan.env_sizes {
        let _ = writeln!(report, "### {size} x {size} m\n");
        let _ = writeln!(report, "{}", tables::env_table(size, &env_cells, &method_order));
        let diffs = tables::env_differences(size, &env_cells);
        let claims = tables::ranking_claims(size, &env_cells);
        if diffs.is_empty() && !env_cells.is_empty() {
            let _ =
                writeln!(report, "Every paper success rate of this size lies inside our 95 % interval.\n");
        } else if !diffs.is_empty() {
            let _ = writeln!(
                report,
                "**Where we differ from the paper** (paper's rate outside our 95 % interval):\n"
            );
            for d in diffs {
                let _ = writeln!(report, "- {d}");
            }
            let _ = writeln!(report);
        }
        if !claims.is_empty() {
            let _ = writeln!(report, "Headline orderings at the high level:\n");
            for c in claims {
                let _ = writeln!(report, "- {c}");
            }
            let _ = writeln!(report);
        }
        if plan.figures {
            let success = figures::method_bars(
                &fig_dir.join(format!("success_{size}")),
                &format!("Success rate, {size} x {size} m (95 % Wilson interval)"),
                "success (%)",
                size,
                &env_cells,
                &method_order,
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
                &env_cells,
                &method_order,
                &|c| c.energy_j.map(|(m, s)| (m, Whisker::symmetric(m, s))),
                None,
            );
            for f in [success, energy] {
                match f {
                    Ok(Some(f)) => embed(&mut report, out, &f),
                    Ok(None) => {}
                    Err(e) => notes.push(format!("figure failed: {e:#}")),
                }
            }
        }
    }

    if !env_cells.is_empty() {
        report.push_str(&crate::summary::layouts_markdown(&env_cells, Some(&crate::summary::paper_success)));
        report.push('\n');
    }
    if plan.dense_env && plan.suite != Suite::Dense && !env_methods.is_empty() {
        let insts: Vec<Instance> = plan
            .env_sizes
            .iter()
            .flat_map(|&s| {
                plan.env_levels.iter().flat_map(move |&l| plan.cell_instances_in(Suite::Dense, s, l))
            })
            .collect();
        let dir = out.join("env-dense");
        let rows = eval_stage(
            "environment comparison, dense suite",
            &dir,
            &env_methods,
            &insts,
            &factory,
            opts.restart,
            progress,
            &mut times,
        )?;
        let cells = summarise(&rows, &method_order);
        trinav_core::io::write_atomic(&dir.join("summary.csv"), to_csv(&cells).as_bytes())?;
        let _ = writeln!(
            report,
            "### The dense suite
"
        );
        let _ = writeln!(
            report,
            "The same methods and instances on the `dense` suite (obstacles over the whole target ring, \
             targets all around it: the rules before the calibration; docs/evaluation.md), whose worlds \
             differ from the paper's, so its `Paper %` column is for orientation only.\n"
        );
        for &size in &plan.env_sizes {
            let _ = writeln!(report, "#### {size} x {size} m, dense\n");
            let _ = writeln!(report, "{}", tables::env_table(size, &cells, &method_order));
        }
    }

    // ---- 2. Ablations -----------------------------------------------------------------
    let _ = writeln!(report, "## 2. Grid-map and reward ablations\n");
    let abl_insts = plan.cell_instances(20, Level::Moderate);
    let mut abl_sources: BTreeMap<String, Source> = BTreeMap::new();
    let mut abl_cells: Vec<CellSummary> = Vec::new();
    if plan.ablations {
        let cache = out.join("cache").join("ablations");
        let standard = ck_of("ppo-standard");
        let t_train = Instant::now();
        let mut trained_any = false;
        for v in ablation::variants() {
            if abl_sources.contains_key(&v.id) {
                continue;
            }
            let s = ablation::resolve(&v, standard.as_deref(), &opts.policies, &cache, &plan.train, &|m| {
                progress.log(m)
            });
            trained_any |= matches!(s, Source::Trained(..));
            abl_sources.insert(v.id.clone(), s);
        }
        // Variants trained with another budget than the shipped policy (1M steps) are not
        // comparable with it: retrain the default configuration the same way.
        let long = ablation::base_preset().long_steps;
        let mismatch = abl_sources
            .values()
            .any(|s| matches!(s, Source::Cached(_, r) | Source::Trained(_, r) if r.steps != long));
        if mismatch {
            let v = ablation::Variant {
                id: RETRAINED_DEFAULT.into(),
                table: "",
                param_label: "",
                is_default: false,
                env: ablation::base_preset().env,
            };
            let s = ablation::resolve(&v, None, &opts.policies, &cache, &plan.train, &|m| progress.log(m));
            trained_any |= matches!(s, Source::Trained(..));
            abl_sources.insert(v.id.clone(), s);
        }
        if trained_any {
            times.push(StageTime {
                name: "ablation training".into(),
                seconds: t_train.elapsed().as_secs_f64(),
                ..Default::default()
            });
        }
        let mut methods = Vec::new();
        for (id, s) in &abl_sources {
            if let Some(ck) = s.checkpoint() {
                let m = format!("abl:{id}");
                factory.alias(&m, Alias { checkpoint: ck.to_path_buf(), sshape: None });
                methods.push(m);
            }
        }
        if !methods.is_empty() {
            let rows = eval_stage(
                "ablations",
                &out.join("ablations"),
                &methods,
                &abl_insts,
                &factory,
                opts.restart,
                progress,
                &mut times,
            )?;
            let order: Vec<String> = methods.clone();
            abl_cells = summarise(&rows, &order);
        }
        let missing = abl_sources.values().filter(|s| matches!(s, Source::Missing(_))).count();
        let retrained = abl_cells.iter().find(|c| c.method == format!("abl:{RETRAINED_DEFAULT}"));
        let _ = writeln!(
            report,
            "Setting: 20 x 20 m, moderate (the paper's `ABLATION_SETTING`), standard method \
             (`paper-standard` preset, no S-shape), {} instances per row. Each variant changes one \
             field of the preset's `NavEnvConfig` and is trained with seed {} for {} environment \
             steps ({}); the row whose configuration is the preset's uses the shipped `paper-standard` \
             policy, which is the paper's default row in every table (the preset uses the paper's \
             2 x 2 m grid). {} of {} checkpoints \
             (14 variants, the default, and the retrained default when budgets differ) are \
             available in this run.\n",
            abl_insts.len(),
            plan.train.seed,
            plan.train.steps,
            if plan.train.steps == PAPER_STEPS { "the paper's budget" } else { "the preset's long budget" },
            abl_sources.len() - missing,
            abl_sources.len()
        );
        if retrained.is_some() {
            let _ = writeln!(
                report,
                "**Budgets differ:** the variants were trained for fewer steps than the shipped \
                 `paper-standard` policy ({} steps) that the **default** rows use, so each table \
                 also has a row *default, retrained like the variants* (the default configuration \
                 trained with the variants' seed and budget): compare the variants with that row, \
                 not with the shipped default. Its paper columns repeat the paper's default row.\n",
                ablation::base_preset().long_steps
            );
        }
        if missing > 0 {
            let _ = writeln!(
                report,
                "**Not all variants evaluated:** {missing} variant(s) have neither a shipped checkpoint \
                 (`<policies>/ablations/<id>/`) nor a cached one, and this run {}. Their rows show the \
                 paper's numbers only. Run `trinav reproduce` (full) or `trinav reproduce --quick \
                 --train-ablations` to train them (cached afterwards).\n",
                if plan.train.train_missing { "failed to train them" } else { "does not train (quick mode)" }
            );
        }
        let tabs: Vec<LabelledTable> = paper::ablation_tables().into_iter().take(7).collect();
        let all = ablation::variants();
        for t in &tabs {
            let _ = writeln!(report, "### {} (`{}`)\n", t.info.caption, t.info.label);
            let lines: Vec<tables::AblationLine<'_>> = all
                .iter()
                .filter(|v| v.table == t.info.label)
                .zip(t.rows.iter())
                .map(|(v, r)| {
                    let m = format!("abl:{}", v.id);
                    tables::AblationLine {
                        param_label: r.param_label,
                        is_default: r.is_default,
                        paper: r.metrics,
                        ours: abl_cells.iter().find(|c| c.method == m),
                        source: abl_sources
                            .get(&v.id)
                            .map(|s| format!("`{}`: {}", v.id, s.describe()))
                            .unwrap_or_default(),
                    }
                })
                .collect();
            let best = tables::best_row_sentence(&lines);
            let mut lines = lines;
            if let (Some(c), Some(d)) = (retrained, t.rows.iter().find(|r| r.is_default)) {
                lines.push(tables::AblationLine {
                    param_label: "default, retrained like the variants",
                    is_default: false,
                    paper: d.metrics,
                    ours: Some(c),
                    source: abl_sources
                        .get(RETRAINED_DEFAULT)
                        .map(|s| format!("`{RETRAINED_DEFAULT}`: {}", s.describe()))
                        .unwrap_or_default(),
                });
            }
            let _ = writeln!(report, "{}", tables::ablation_table(t, &lines, false));
            let _ = writeln!(report, "{best}\n");
            let _ = writeln!(report, "Paper's note: {}\n", t.info.note);
        }
    } else {
        let _ = writeln!(report, "Not run (disabled in this plan).\n");
    }

    // ---- 3. S-shape -------------------------------------------------------------------
    let _ = writeln!(report, "## 3. S-shape amplitude and frequency, with energy\n");
    let sshape_insts = plan.cell_instances(20, Level::High);
    let tau = std::f64::consts::TAU;
    let ss_default = SShapeConfig::default();
    let ss_variants: Vec<(String, Option<SShapeConfig>)> = vec![
        ("sshape:A0".into(), None),
        ("sshape:A0.5-w0.8".into(), Some(ss_default)),
        ("sshape:A1-w0.8".into(), Some(SShapeConfig { amplitude: 1.0, ..ss_default })),
        ("sshape:A0.5-w0.1".into(), Some(SShapeConfig { omega: 0.1 * tau, ..ss_default })),
        ("sshape:A0.5-w1.6".into(), Some(SShapeConfig { omega: 1.6 * tau, ..ss_default })),
    ];
    let enhanced = ck_of("ppo-enhanced");
    let mut ss_cells = Vec::new();
    if plan.sshape {
        if let Some(ck) = &enhanced {
            let mut methods = Vec::new();
            for (m, s) in &ss_variants {
                factory.alias(m, Alias { checkpoint: ck.clone(), sshape: *s });
                methods.push(m.clone());
            }
            let rows = eval_stage(
                "s-shape",
                &out.join("sshape"),
                &methods,
                &sshape_insts,
                &factory,
                opts.restart,
                progress,
                &mut times,
            )?;
            ss_cells = summarise(&rows, &methods);
        } else {
            let _ = writeln!(report, "**Not run:** no shipped `paper-enhanced` policy.\n");
        }
        let _ = writeln!(
            report,
            "Setting: 20 x 20 m, high, the shipped enhanced policy (`paper-enhanced`, trained without \
             S-shape, which it gets only in flight: docs/training.md) wrapped at execution in `SShape` \
             with each (A, w); epsilon = {} rad/s; \
             commands clipped to the yaw-rate bounds (A w exceeds r_max for every row but A = 0). \
             A = 0 is the same policy with no S-shape wrapper (\"without S-shape movement\"). {} \
             instances per row. Energy is our kinematic-model surrogate over successful episodes (the \
             paper's is Webots battery consumption), so compare energies between rows, not with the \
             paper in absolute terms.\n",
            ss_default.epsilon,
            sshape_insts.len()
        );
        for (t, ids) in [
            (&paper::SSHAPE_AMPLITUDE, ["sshape:A0", "sshape:A0.5-w0.8", "sshape:A1-w0.8"]),
            (&paper::SSHAPE_FREQUENCY, ["sshape:A0.5-w0.1", "sshape:A0.5-w0.8", "sshape:A0.5-w1.6"]),
        ] {
            let lt = paper::ablation_table(t.info.label).expect("table");
            let _ = writeln!(report, "### {} (`{}`)\n", lt.info.caption, lt.info.label);
            let lines: Vec<tables::AblationLine<'_>> = lt
                .rows
                .iter()
                .zip(ids)
                .map(|(r, id)| tables::AblationLine {
                    param_label: r.param_label,
                    is_default: r.is_default,
                    paper: r.metrics,
                    ours: ss_cells.iter().find(|c| c.method == id),
                    source: format!("`{id}`"),
                })
                .collect();
            let _ = writeln!(report, "{}", tables::ablation_table(&lt, &lines, true));
            let _ = writeln!(report, "{}\n", tables::best_row_sentence(&lines));
            let _ = writeln!(report, "Paper's note: {}\n", lt.info.note);
        }
    } else {
        let _ = writeln!(report, "Not run (disabled in this plan).\n");
    }

    // ---- 4. Model efficiency ------------------------------------------------------------
    let _ = writeln!(report, "## 4. Model efficiency (`tab:model_efficiency`)\n");
    if plan.efficiency {
        let t0 = Instant::now();
        let mut eff = Vec::new();
        for m in ["ppo-standard", "ppo-nomap"] {
            if let Some(ck) = ck_of(m) {
                match efficiency::measure(m, &ck, plan.latency_calls) {
                    Ok(e) => eff.push(e),
                    Err(e) => notes.push(format!("efficiency of {m} failed: {e:#}")),
                }
            }
        }
        times.push(StageTime {
            name: "model efficiency".into(),
            seconds: t0.elapsed().as_secs_f64(),
            ..Default::default()
        });
        if eff.is_empty() {
            let _ = writeln!(report, "**Not run:** no shipped `paper-standard` or `paper-nomap` policy.\n");
        } else {
            let _ = writeln!(
                report,
                "Measured on this machine, single-threaded, {} timed calls after a warm-up; the full \
                 planner step is the median of one 20 x 20 high episode's planner calls (layout 0, \
                 target 0). The paper's latency hardware is not stated.\n",
                plan.latency_calls
            );
            let _ = writeln!(report, "{}", efficiency::table(&eff));
            if let Some(e) = eff.iter().find(|e| e.method == "ppo-standard") {
                if e.params as u64 != paper::MODEL_EFFICIENCY.total_parameters {
                    let _ = writeln!(
                        report,
                        "**Differs:** our standard policy has {} parameters, the paper's 17,283.\n",
                        e.params
                    );
                } else {
                    let _ = writeln!(report, "Parameter count and size match the paper exactly.\n");
                }
                let _ = writeln!(
                    report,
                    "Our inference is {:.0}x faster than the paper's {:.2} ms (Rust, no framework \
                     overhead); the full step including the 128 x 128 grid map is {:.3} ms.\n",
                    paper::MODEL_EFFICIENCY.inference_latency_ms / e.act_median_ms,
                    paper::MODEL_EFFICIENCY.inference_latency_ms,
                    e.step_median_ms
                );
            }
        }
    } else {
        let _ = writeln!(report, "Not run (disabled in this plan).\n");
    }

    // ---- 5. Figures -----------------------------------------------------------------------
    let _ = writeln!(report, "## 5. Figures\n");
    if plan.figures {
        let t0 = Instant::now();
        let _ = writeln!(report, "### Test environments (layout seed {})\n", plan.first_layout);
        match figures::suite_layouts(&fig_dir, plan.suite, plan.first_layout) {
            Ok(figs) => {
                let _ = writeln!(report, "| | none | low | moderate | high |\n|---|---|---|---|---|");
                for size in [5u32, 20] {
                    let _ = write!(report, "| {size} x {size} m |");
                    for f in figs.iter().filter(|f| f.caption.starts_with(&format!("{size} x"))) {
                        let _ = write!(report, " ![{}]({}) |", f.caption, rel(out, &f.png));
                    }
                    let _ = writeln!(report);
                }
                let _ = writeln!(report);
            }
            Err(e) => notes.push(format!("suite figure failed: {e:#}")),
        }
        let inst = showcase_instance(&env_rows, plan.suite, plan.first_layout);
        let _ = writeln!(report, "### Trajectories of every method on one instance\n");
        match figures::trajectories(&fig_dir, &factory, &method_order, &inst) {
            Ok((f, outcomes)) => {
                embed(&mut report, out, &f);
                let _ = writeln!(
                    report,
                    "Outcomes: {}. Heading arrows coloured by yaw (-pi purple, pi yellow).\n",
                    outcomes
                        .iter()
                        .map(|(m, o)| format!("{} {o}", paper_name(m)))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            Err(e) => notes.push(format!("trajectory figure failed: {e:#}")),
        }
        let _ = writeln!(report, "### Path steps: environment | G | g\n");
        let (pm, pck) = match (ck_of("ppo-enhanced"), ck_of("ppo-standard")) {
            (Some(c), _) => ("ppo-enhanced", Some((c, Some(ss_default)))),
            (None, Some(c)) => ("ppo-standard", Some((c, None))),
            _ => ("", None),
        };
        match pck {
            Some((ck, s)) => {
                let r = trinav_ppo::Policy::load(&ck)
                    .map_err(anyhow::Error::from)
                    .and_then(|p| factory::learned_planner(p, pm, &inst.scenario(&Files::new())?))
                    .and_then(|lp| figures::path_steps(&fig_dir, lp, s, &inst, 4));
                match r {
                    Ok(figs) => {
                        let _ = writeln!(
                            report,
                            "{} on the same instance; G is the planner's own grid map (robot-centred, \
                             heading up), g its 8 x 8 block mean fed to the policy.\n",
                            paper_name(pm)
                        );
                        for f in &figs {
                            embed(&mut report, out, f);
                        }
                    }
                    Err(e) => notes.push(format!("path-step figure failed: {e:#}")),
                }
            }
            None => {
                let _ = writeln!(report, "Not drawn: no shipped policy with a grid map.\n");
            }
        }
        let _ = writeln!(report, "### Training curves of the shipped policies\n");
        let mut any = false;
        for (_, p) in LEARNED_METHODS {
            let dir = opts.policies.join(p);
            let Some(csv) =
                [dir.join("progress.csv"), dir.join("../progress.csv")].into_iter().find(|c| c.is_file())
            else {
                continue;
            };
            match figures::training_curves(&csv, &fig_dir.join(format!("curves_{p}")), p) {
                Ok(f) => {
                    embed(&mut report, out, &f);
                    any = true;
                }
                Err(e) => notes.push(format!("training curves of {p} failed: {e:#}")),
            }
        }
        if !any {
            let _ = writeln!(report, "No `progress.csv` next to any shipped policy.\n");
        }
        times.push(StageTime {
            name: "figures".into(),
            seconds: t0.elapsed().as_secs_f64(),
            ..Default::default()
        });
    } else {
        let _ = writeln!(report, "Not drawn (disabled in this plan).\n");
    }

    // ---- Not reproduced, notes, header ---------------------------------------------------
    let _ = writeln!(
        report,
        "## Not reproduced\n\nThe real-flight tables (`tab:real_test_info_*`) need the Crazyflie; \
         `trinav` has no recorded flights in this report.\n"
    );
    if !notes.is_empty() {
        let _ = writeln!(report, "## Notes from this run\n");
        for n in &notes {
            let _ = writeln!(report, "- {n}");
        }
        let _ = writeln!(report);
    }
    let seconds = t_all.elapsed().as_secs_f64();
    let episodes_run: usize = times.iter().map(|t| t.episodes_run).sum();
    let header = header(opts, &times, seconds, &learned);
    let path = out.join("report.md");
    trinav_core::io::write_atomic(&path, format!("{header}{report}").as_bytes())?;
    Ok(Outcome { report: path, seconds, episodes_run })
}

/// The 20 x 20 high instance on which most methods succeeded (ties: the first), so the
/// trajectory figure shows paths rather than early collisions.
fn showcase_instance(rows: &[EpisodeRow], suite: Suite, first_layout: u64) -> Instance {
    let mut count: BTreeMap<(u64, usize), usize> = BTreeMap::new();
    for r in rows {
        if let Some((20, Level::High, layout_seed)) = r.instance.suite_cell() {
            *count.entry((layout_seed, r.instance.target)).or_default() +=
                usize::from(r.outcome == "success");
        }
    }
    let best = count.iter().max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0))).map(|(k, _)| *k);
    let (layout_seed, target) = best.unwrap_or((first_layout, 0));
    Instance::suite(suite, 20, Level::High, layout_seed, target)
}

fn header(
    opts: &Options,
    times: &[StageTime],
    seconds: f64,
    learned: &[(String, PathBuf, Option<SShapeConfig>)],
) -> String {
    let plan = &opts.plan;
    let mut s = String::new();
    let _ = writeln!(s, "# trinav: reproduction of the paper's tables\n");
    let _ = writeln!(
        s,
        "Mode: **{}**. Command: `{}`. Wall time of this invocation: {:.0} s ({} worker threads).\n",
        if plan.quick { "quick" } else { "full" },
        opts.command,
        seconds,
        rayon::current_num_threads()
    );
    let _ = writeln!(
        s,
        "Instances: layout seeds {}..{} x {} target(s) = {} episodes per (method, cell); every \
         instance (layout, target, simulator seed) is identical for every method. Kinematic vehicle \
         model, sensor noise on. Policies from `{}`: {}.\n",
        plan.first_layout,
        plan.first_layout + plan.layouts,
        plan.targets,
        plan.layouts as usize * plan.targets,
        opts.policies.display(),
        if learned.is_empty() {
            "none found".to_string()
        } else {
            learned.iter().map(|(m, _, _)| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        }
    );
    if plan.quick {
        let _ = writeln!(
            s,
            "Quick mode: with {} episodes per cell the 95 % intervals are wide (about ±20 points at \
             50 %); a paper number inside our interval is weak evidence. The full run (`trinav \
             reproduce`) uses 96 layouts x 4 targets = 384 per cell (±5 points).\n",
            plan.layouts as usize * plan.targets
        );
    }
    let _ = writeln!(s, "### Conventions\n");
    let _ = writeln!(
        s,
        "- Success: target reached (capture radius 0.1 m) without collision or exit within 512 \
           steps; rate with its 95 % Wilson interval over all episodes.\n\
         - Plan time: mean wall time of the planner call per step (map update + features + \
           inference, or the solver), averaged over all episodes, on this machine.\n\
         - Path length, smoothness and energy: over **successful** episodes only (a collision after \
           a few steps would otherwise read as a short, smooth, cheap path).\n\
         - Clearance: mean over steps of the distance to the nearest obstacle **centre** (the \
           paper's formula), over all episodes; N/A without obstacles. The surface convention is in \
           the per-stage `summary.csv`.\n\
         - Smoothness: sum of absolute turning angles between consecutive motion vectors (rad).\n\
         - Energy: the simulator's electrical-energy surrogate for the kinematic model (J); the \
           paper's is Webots battery consumption.\n"
    );
    let _ = writeln!(
        s,
        "### Stage times\n\n| stage | wall time (s) | episodes (run now / total) |\n|---|---|---|"
    );
    for t in times {
        let _ = writeln!(s, "| {} | {:.1} | {} / {} |", t.name, t.seconds, t.episodes_run, t.episodes_total);
    }
    let _ = writeln!(
        s,
        "\nPer-episode CSVs: `env/episodes.csv`, `ablations/episodes.csv`, `sshape/episodes.csv` \
         (a rerun resumes and only runs missing episodes). Figures: `figures/` (PNG; SVG beside the \
         charts, trajectories, suite layouts and path-step panels).\n"
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans() {
        let q = Plan::quick();
        assert_eq!(q.cell_instances(20, Level::High).len(), 96);
        assert_eq!(q.env_methods.len(), 8);
        let f = Plan::full();
        assert_eq!(f.cell_instances(5, Level::None).len(), 384);
        assert!(f.train.train_missing && q.train.train_missing);
        assert_eq!(q.train.steps, PAPER_STEPS);
    }

    #[test]
    fn tiny_end_to_end() {
        let dir = std::env::temp_dir().join(format!("trinav-repro-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = Plan {
            env_sizes: vec![5],
            env_levels: vec![Level::Low],
            env_methods: vec!["goal".into(), "apf".into(), "ppo-standard".into()],
            layouts: 1,
            targets: 1,
            ablations: false,
            sshape: false,
            efficiency: false,
            figures: true,
            ..Plan::quick()
        };
        let opts = Options {
            out: dir.clone(),
            policies: dir.join("no-policies"),
            threads: Some(1),
            plan,
            command: "test".into(),
            restart: false,
        };
        let o = run(&opts, &Silent).unwrap();
        let md = std::fs::read_to_string(&o.report).unwrap();
        assert!(md.contains("## 1. Environment comparison"), "{md}");
        assert!(md.contains("| low | APF |"), "{md}");
        assert!(md.contains("| low | Goal (blind) |"), "{md}");
        assert!(md.contains("`ppo-standard`"), "missing-policy note: {md}");
        assert!(md.contains("### Conventions"));
        assert!(md.contains("](figures/trajectories.png)"), "{md}");
        assert!(dir.join("figures/trajectories.svg").is_file());
        assert!(dir.join("figures/suite_20_high.png").is_file());
        // Both suites: the paper suite's table and the dense suite's second table.
        assert_eq!(o.episodes_run, 4);
        assert!(md.contains("### The dense suite") && md.contains("#### Success per layout"), "{md}");
        assert!(dir.join("env/manifest.json").is_file() && dir.join("env-dense/manifest.json").is_file());
        // A rerun resumes: nothing left to run.
        let o2 = run(&opts, &Silent).unwrap();
        assert_eq!(o2.episodes_run, 0);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
