//! Episode traces as JSON Lines (schema: `docs/trace-format.md`): one header object, one
//! object per control step, one outcome object. Written atomically (temp file + rename).

use crate::{
    dynamics::DynamicsKind,
    episode::{EpisodeSummary, FinalState, StepRecord},
    obstacle::ObstacleSpec,
    scenario::{EpisodeConfig, StartPose, Target, VehicleConfig, WindConfig},
    sensor::SensorConfig,
    sim::{Sim, Termination},
    workspace::Workspace,
};
use serde::{Deserialize, Serialize};
use std::{
    fs::File,
    io::{BufRead, Write},
    path::{Path, PathBuf},
};
use trinav_core::io::{AtomicFile, IoError};

/// Trace format version written in every header.
pub const TRACE_VERSION: u32 = 1;

/// The first line of a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceHeader {
    /// Always `"trinav-trace"`.
    pub format: String,
    /// [`TRACE_VERSION`].
    pub version: u32,
    /// Scenario name.
    pub scenario: String,
    /// Workspace.
    pub workspace: Workspace,
    /// Start pose.
    pub start: StartPose,
    /// Static obstacles (cylinders `x, y, radius`; walls `x1, y1, x2, y2, thickness`).
    pub static_obstacles: Vec<ObstacleSpec>,
    /// Moving obstacles with their motion (positions per step are in the step lines).
    pub dynamic_obstacles: Vec<ObstacleSpec>,
    /// Index of the target in the scenario.
    pub target_index: usize,
    /// The target (`x, y, radius`).
    pub target: Target,
    /// Vehicle settings.
    pub vehicle: VehicleConfig,
    /// Sensor settings (`beams[]` with `angle, mount_x, mount_y`; `max_range`; noise).
    pub sensors: SensorConfig,
    /// Episode settings.
    pub episode: EpisodeConfig,
    /// Wind.
    pub wind: WindConfig,
    /// Dynamics model.
    pub dynamics: DynamicsKind,
    /// Whether sensor noise was on.
    pub sensor_noise: bool,
    /// Noise seed.
    pub seed: u64,
    /// Planner name.
    pub planner: String,
}

impl TraceHeader {
    /// The header of an episode of `sim` (call before running it) flown by `planner`.
    pub fn new(sim: &Sim, planner: &str) -> Self {
        let sc = sim.scenario();
        let (dynamic, statics): (Vec<ObstacleSpec>, Vec<ObstacleSpec>) =
            sc.obstacles.iter().partition(|o| o.is_dynamic());
        Self {
            format: "trinav-trace".into(),
            version: TRACE_VERSION,
            scenario: sc.name.clone(),
            workspace: sc.workspace,
            start: sc.start,
            static_obstacles: statics,
            dynamic_obstacles: dynamic,
            target_index: sim.target_index(),
            target: sc.targets[sim.target_index()],
            vehicle: sc.vehicle,
            sensors: sc.sensors.clone(),
            episode: sc.episode,
            wind: sc.wind,
            dynamics: sim.options().dynamics,
            sensor_noise: sim.options().sensor_noise,
            seed: sim.options().seed,
            planner: planner.into(),
        }
    }
}

/// The last line of a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceOutcome {
    /// Why the episode ended.
    pub termination: Termination,
    /// Control steps taken.
    pub steps: usize,
    /// Total energy (J).
    pub energy_j: f64,
    /// Path length (m).
    pub path_length_m: f64,
    /// State after the last step.
    pub final_state: FinalState,
    /// What a collision was with (collisions only; absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<crate::Contact>,
}

impl TraceOutcome {
    /// From a summary.
    pub fn of(s: &EpisodeSummary) -> Self {
        Self {
            termination: s.termination,
            steps: s.steps,
            energy_j: s.energy_j,
            path_length_m: s.path_length(),
            final_state: s.final_state,
            contact: s.contact,
        }
    }
}

/// One line of a trace, tagged by `"type"`.
#[allow(clippy::large_enum_variant)] // one header per file; boxing would only complicate readers
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum TraceLine {
    /// First line.
    Header(TraceHeader),
    /// One per control step.
    Step(StepRecord),
    /// Last line.
    Outcome(TraceOutcome),
}

/// A whole trace read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Header.
    pub header: TraceHeader,
    /// Steps in order.
    pub steps: Vec<StepRecord>,
    /// Outcome (absent if the file was cut short).
    pub outcome: Option<TraceOutcome>,
}

/// Errors reading or writing a trace.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// I/O error on the file.
    #[error("trace `{path}`")]
    Io {
        /// File path.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A line is not valid trace JSON.
    #[error("trace `{path}` line {line}: {message}")]
    Format {
        /// File path.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// Writes a trace to a temporary file next to `path` and renames it into place on
/// [`TraceWriter::finish`], so readers never see half a trace. Dropping an unfinished
/// writer removes the temporary file.
pub struct TraceWriter {
    out: AtomicFile,
}

impl TraceWriter {
    /// Opens the temporary file.
    pub fn create(path: &Path) -> Result<Self, TraceError> {
        Ok(Self { out: AtomicFile::create(path)? })
    }

    /// Writes one line.
    pub fn write(&mut self, line: &TraceLine) -> Result<(), TraceError> {
        let written = serde_json::to_writer(&mut self.out, line).map_err(std::io::Error::other);
        written
            .and_then(|()| self.out.write_all(b"\n"))
            .map_err(|source| TraceError::Io { path: self.out.temp_path().to_path_buf(), source })
    }

    /// Writes the header, every record and the outcome of a finished episode.
    pub fn write_episode(
        &mut self,
        header: &TraceHeader,
        summary: &EpisodeSummary,
    ) -> Result<(), TraceError> {
        self.write(&TraceLine::Header(header.clone()))?;
        for r in &summary.records {
            self.write(&TraceLine::Step(r.clone()))?;
        }
        self.write(&TraceLine::Outcome(TraceOutcome::of(summary)))
    }

    /// Flushes, syncs and renames the file into place.
    pub fn finish(self) -> Result<(), TraceError> {
        Ok(self.out.commit()?)
    }
}

impl From<IoError> for TraceError {
    fn from(e: IoError) -> Self {
        TraceError::Io { path: e.path, source: e.source }
    }
}

/// Writes a finished episode as a trace file (atomically).
pub fn write_trace(path: &Path, header: &TraceHeader, summary: &EpisodeSummary) -> Result<(), TraceError> {
    let mut w = TraceWriter::create(path)?;
    w.write_episode(header, summary)?;
    w.finish()
}

/// Reads a trace file.
pub fn read_trace(path: &Path) -> Result<Trace, TraceError> {
    let f = File::open(path).map_err(|source| TraceError::Io { path: path.to_path_buf(), source })?;
    let mut header = None;
    let mut steps = Vec::new();
    let mut outcome = None;
    for (i, line) in std::io::BufReader::new(f).lines().enumerate() {
        let line = line.map_err(|source| TraceError::Io { path: path.to_path_buf(), source })?;
        if line.trim().is_empty() {
            continue;
        }
        let fmt = |message: String| TraceError::Format { path: path.to_path_buf(), line: i + 1, message };
        match serde_json::from_str::<TraceLine>(&line).map_err(|e| fmt(e.to_string()))? {
            TraceLine::Header(h) if header.is_none() && i == 0 => header = Some(h),
            TraceLine::Header(_) => return Err(fmt("a header is allowed only on the first line".into())),
            TraceLine::Step(s) => steps.push(s),
            TraceLine::Outcome(o) => outcome = Some(o),
        }
    }
    let header = header.ok_or_else(|| TraceError::Format {
        path: path.to_path_buf(),
        line: 1,
        message: "missing header line".into(),
    })?;
    Ok(Trace { header, steps, outcome })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: the OS error was both the source and part of the message, so every
    /// error chain printed it twice.
    #[test]
    fn an_io_error_is_reported_once_in_the_chain() {
        let e = read_trace(Path::new("/nonexistent-dir/trace.jsonl")).unwrap_err();
        let os = std::error::Error::source(&e).expect("the io::Error is the source").to_string();
        let chain = format!("{e}: {os}");
        assert_eq!(chain.matches(&os).count(), 1, "{chain}");
        assert!(e.to_string().contains("/nonexistent-dir/trace.jsonl"), "{e}");
    }
}
