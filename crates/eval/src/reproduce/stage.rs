//! What every stage shares: the planner factory, the shipped policies, progress, the
//! stage times and the run's notes, and the resumable evaluation of one stage directory.

use super::factory::{Alias, ReproFactory};
use super::{ablation, Options, Progress};
use crate::manifest::{self, Manifest};
use crate::method::MethodId;
use crate::runner::{read_rows, run_eval, EpisodeRow, EvalSpec, Files, Instance};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;
use trinav_planners::SShapeConfig;
use trinav_sim::DynamicsKind;

/// Wall time and episode counts of one stage.
#[derive(Debug, Clone, Default)]
pub struct StageTime {
    /// Stage name as the report prints it.
    pub name: String,
    /// Wall time (s).
    pub seconds: f64,
    /// Episodes the stage covers.
    pub episodes_total: usize,
    /// Episodes flown in this invocation (the rest were resumed from its CSV).
    pub episodes_run: usize,
}

/// A learned method whose shipped checkpoint exists.
#[derive(Debug, Clone)]
pub struct Shipped {
    /// The method.
    pub method: MethodId,
    /// Its checkpoint directory.
    pub checkpoint: PathBuf,
    /// The S-shape its preset applies at execution.
    pub sshape: Option<SShapeConfig>,
}

/// The learned methods of the paper whose shipped checkpoint exists under `policies`.
fn shipped_learned(policies: &Path) -> Vec<Shipped> {
    MethodId::PAPER_LEARNED
        .into_iter()
        .filter_map(|method| {
            let preset_name = method.preset_name()?;
            let checkpoint = ablation::checkpoint_in(&policies.join(preset_name))?;
            let sshape = method.preset().and_then(|p| p.execution_sshape);
            Some(Shipped { method, checkpoint, sshape })
        })
        .collect()
}

/// The state the stages share, in the order they run.
pub struct Stages<'a> {
    /// What and where.
    pub opts: &'a Options,
    /// Registry methods plus the stages' aliases.
    pub factory: ReproFactory<'a>,
    /// Progress bars and log lines.
    pub progress: &'a dyn Progress,
    /// The shipped learned policies found.
    pub shipped: Vec<Shipped>,
    /// Stage times, in the order the stages ran.
    pub times: Vec<StageTime>,
    /// Notes for the report's last section (missing policies, failed figures).
    pub notes: Vec<String>,
}

impl<'a> Stages<'a> {
    /// Finds the shipped policies and registers each under its method name.
    pub fn new(
        opts: &'a Options,
        registry: &'a crate::registry::Registry,
        progress: &'a dyn Progress,
    ) -> Self {
        let mut factory = ReproFactory::new(registry);
        let shipped = shipped_learned(&opts.policies);
        for s in &shipped {
            factory.alias(s.method.name(), Alias { checkpoint: s.checkpoint.clone(), sshape: s.sshape });
        }
        Self { opts, factory, progress, shipped, times: Vec::new(), notes: Vec::new() }
    }

    /// The shipped checkpoint of a learned method, if found.
    pub fn checkpoint(&self, method: MethodId) -> Option<PathBuf> {
        self.shipped.iter().find(|s| s.method == method).map(|s| s.checkpoint.clone())
    }

    /// Records the wall time of a stage that flies no episodes.
    pub fn time(&mut self, name: &str, since: Instant) {
        self.times.push(StageTime {
            name: name.into(),
            seconds: since.elapsed().as_secs_f64(),
            ..Default::default()
        });
    }

    /// Runs `methods` on `insts` into `dir/episodes.csv`. Rows of a method whose sources
    /// (checkpoint digests, S-shape setting) changed since they were flown are flown again;
    /// any other difference from the directory's manifest is refused unless `restart`.
    pub fn eval(
        &mut self,
        name: &str,
        dir: &Path,
        methods: &[String],
        insts: &[Instance],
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
        let new = Manifest::of(&spec, &self.factory)?;
        if !self.opts.restart {
            self.drop_stale_rows(name, dir, &new)?;
        }
        manifest::claim(dir, &new, self.opts.restart)?;
        let before = read_rows(&csv)?.len();
        let total = spec.methods.len() * spec.instances.len();
        let t0 = Instant::now();
        self.progress.stage(name);
        let rows = run_eval(&spec, &self.factory, &csv, self.progress)?;
        self.progress.finish();
        let after = read_rows(&csv)?.len();
        self.times.push(StageTime {
            name: name.into(),
            seconds: t0.elapsed().as_secs_f64(),
            episodes_total: total,
            episodes_run: after.saturating_sub(before),
        });
        Ok(rows)
    }

    /// Removes the rows (and manifest entries) of methods whose sources changed.
    fn drop_stale_rows(&self, name: &str, dir: &Path, new: &Manifest) -> Result<()> {
        let manifest_path = dir.join(manifest::MANIFEST_FILE);
        let Some(mut old) = manifest::read(&manifest_path)? else { return Ok(()) };
        let stale: Vec<String> = new
            .methods
            .keys()
            .filter(|m| old.methods.get(*m).is_some_and(|o| Some(o) != new.methods.get(*m)))
            .cloned()
            .collect();
        if stale.is_empty() {
            return Ok(());
        }
        self.progress.log(&format!("{name}: checkpoints changed for {stale:?}; re-evaluating them"));
        let csv = dir.join("episodes.csv");
        let mut s = EpisodeRow::header().to_string();
        for r in read_rows(&csv)?.iter().filter(|r| !stale.contains(&r.method)) {
            s.push_str(&r.to_line());
        }
        trinav_core::io::write_atomic(&csv, s.as_bytes())?;
        old.methods.retain(|m, _| !stale.contains(m));
        trinav_core::io::write_atomic(&manifest_path, serde_json::to_string_pretty(&old)?.as_bytes())?;
        Ok(())
    }
}
