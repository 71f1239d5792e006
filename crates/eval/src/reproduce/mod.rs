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
pub mod ablation_stage;
pub mod efficiency;
pub mod env;
pub mod factory;
pub mod figure_stage;
pub mod figures;
pub mod report;
pub mod sshape;
pub mod stage;
pub mod tables;

use crate::method::MethodId;
use crate::registry::Registry;
use crate::runner::{instances, EpisodeProgress, Instance};
use ablation::TrainPlan;
use anyhow::{Context, Result};
use report::{Reports, RunFacts};
use stage::Stages;
use std::path::PathBuf;
use std::time::Instant;
use trinav_nav::presets::PAPER_STEPS;
use trinav_sim::{Level, Suite, SuiteSize};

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
    pub env_sizes: Vec<SuiteSize>,
    /// Environment comparison: levels.
    pub env_levels: Vec<Level>,
    /// Environment comparison: methods, in table order.
    pub env_methods: Vec<MethodId>,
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

/// Every method of the environment comparison: the paper's five plus DWA, APF, oracle.
pub const ENV_METHODS: [MethodId; 8] = [
    MethodId::PpoNoMap,
    MethodId::PpoNoMapSshape,
    MethodId::PpoStandard,
    MethodId::PpoEnhanced,
    MethodId::Mpc,
    MethodId::Dwa,
    MethodId::Apf,
    MethodId::Oracle,
];

impl Plan {
    /// Quick mode: 24 layouts x 4 targets = 96 episodes per cell (95 % interval within
    /// about ±10 points); ablation variants without a checkpoint trained with the paper's
    /// 55,296 steps (about 13 s each here).
    pub fn quick() -> Self {
        Plan {
            quick: true,
            suite: Suite::Paper,
            dense_env: true,
            env_sizes: SuiteSize::ALL.to_vec(),
            env_levels: Level::ALL.to_vec(),
            env_methods: ENV_METHODS.to_vec(),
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
        let long = MethodId::PpoStandard.preset().map_or(PAPER_STEPS, |p| p.long_steps);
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
    pub fn cell_instances(&self, size: SuiteSize, level: Level) -> Vec<Instance> {
        self.cell_instances_in(self.suite, size, level)
    }

    /// Instances of one cell of `suite`.
    pub fn cell_instances_in(&self, suite: Suite, size: SuiteSize, level: Level) -> Vec<Instance> {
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

/// Progress reporting (the binary reports it; tests stay silent): each stage's episodes
/// through [`EpisodeProgress`], between [`Progress::stage`] and [`Progress::finish`].
pub trait Progress: EpisodeProgress {
    /// A stage starts.
    fn stage(&self, name: &str);
    /// The stage ended.
    fn finish(&self);
    /// A message.
    fn log(&self, msg: &str);
}

/// No output.
pub struct Silent;

impl EpisodeProgress for Silent {
    fn begin(&self, _: usize, _: f64) {}
    fn done(&self, _: f64) {}
}

impl Progress for Silent {
    fn stage(&self, _: &str) {}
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

/// Runs the plan and writes the report; returns its path.
pub fn run(opts: &Options, progress: &dyn Progress) -> Result<Outcome> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .context("thread pool")?;
    pool.install(|| run_stages(opts, progress))
}

/// Every stage in order, then the report.
fn run_stages(opts: &Options, progress: &dyn Progress) -> Result<Outcome> {
    let t_all = Instant::now();
    let plan = &opts.plan;
    let out = &opts.out;
    std::fs::create_dir_all(out.join("figures")).with_context(|| format!("creating {}", out.display()))?;
    let registry = Registry::new(opts.policies.clone());
    let mut st = Stages::new(opts, &registry, progress);
    let env = env::run(&mut st)?;
    let ablations = if plan.ablations { Some(ablation_stage::run(&mut st)?) } else { None };
    let sshape = if plan.sshape { Some(sshape::run(&mut st)?) } else { None };
    let efficiency = plan.efficiency.then(|| efficiency::run(&mut st));
    let figures = plan.figures.then(|| figure_stage::run(&mut st, &env.methods, &env.rows));
    let reports = Reports { env, ablations, sshape, efficiency, figures };
    let seconds = t_all.elapsed().as_secs_f64();
    let facts = RunFacts { times: &st.times, seconds, shipped: &st.shipped, notes: &st.notes };
    let text = report::render(opts, &reports, &facts);
    let path = out.join("report.md");
    trinav_core::io::write_atomic(&path, text.as_bytes())?;
    let episodes_run = st.times.iter().map(|t| t.episodes_run).sum();
    Ok(Outcome { report: path, seconds, episodes_run })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans() {
        let q = Plan::quick();
        assert_eq!(q.cell_instances(SuiteSize::S20, Level::High).len(), 96);
        assert_eq!(q.env_methods.len(), 8);
        let f = Plan::full();
        assert_eq!(f.cell_instances(SuiteSize::S5, Level::None).len(), 384);
        assert!(f.train.train_missing && q.train.train_missing);
        assert_eq!(q.train.steps, PAPER_STEPS);
    }

    #[test]
    fn tiny_end_to_end() {
        let dir = std::env::temp_dir().join(format!("trinav-repro-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = Plan {
            env_sizes: vec![SuiteSize::S5],
            env_levels: vec![Level::Low],
            env_methods: vec![MethodId::Goal, MethodId::Apf, MethodId::PpoStandard],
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
