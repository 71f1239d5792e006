//! Reading a JSON Lines trace (the trace of `trinav simulate`, or a real flight log with the
//! same fields) and replaying it through a [`GridMap`](crate::GridMap).
//!
//! Parsed fields (everything else is ignored, so logs from other tools work):
//! - header (first line): `sensors.beams[]` with `angle, mount_x, mount_y`;
//!   `sensors.max_range`; `static_obstacles[]` (cylinders `x, y, radius`; walls
//!   `x1, y1, x2, y2, thickness`); `target` (`x, y, radius`); optional `workspace`
//!   (`x_min, x_max, y_min, y_max`) and `start` (`x, y`).
//! - step lines: `t, x, y, yaw, ranges` (array, `null` = no return), optional `dynamic[]`
//!   (`x, y, radius`) and `z, u, r_cmd, r` (unused here).
//! - an outcome line (`"type": "outcome"` or an `outcome` key) is skipped.
//!
//! [`replay`] steps a map through a parsed trace and writes G and g of the chosen steps.

use crate::shapes::{Disc, Wall};
use crate::types::BeamSample;
use crate::{npy, GridConfig, GridError, GridMap};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What the header gives.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceHeader {
    /// Beams in reading order (body FLU), `range` unset.
    pub beams: Vec<BeamSample>,
    /// Sensor max range, metres.
    pub max_range: f64,
    /// Static cylinders.
    pub circles: Vec<Disc>,
    /// Static walls.
    pub walls: Vec<Wall>,
    /// Target (x, y, radius), if given.
    pub target: Option<Disc>,
    /// Workspace bounds (x_min, x_max, y_min, y_max), if given.
    pub workspace: Option<(f64, f64, f64, f64)>,
    /// Start position, if given.
    pub start: Option<(f64, f64)>,
}

/// One control step.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceStep {
    /// Time, seconds.
    pub t: f64,
    /// World x, metres.
    pub x: f64,
    /// World y, metres.
    pub y: f64,
    /// Heading, radians.
    pub yaw: f64,
    /// Readings in beam order (`None` = no return).
    pub ranges: Vec<Option<f64>>,
    /// Moving obstacles at this step.
    pub dynamic: Vec<Disc>,
}

/// A parsed trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Header.
    pub header: TraceHeader,
    /// Steps in file order.
    pub steps: Vec<TraceStep>,
}

/// A line of the trace cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong (names the field).
    pub message: String,
}

impl std::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "trace line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ReplayError {}

fn num(v: &Value, key: &str, line: usize) -> Result<f64, ReplayError> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| ReplayError { line, message: format!("missing or non-numeric field `{key}`") })
}

fn opt_num(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

fn circle(v: &Value, line: usize, default_radius: f64) -> Result<Disc, ReplayError> {
    Ok(Disc {
        x: num(v, "x", line)?,
        y: num(v, "y", line)?,
        radius: opt_num(v, "radius").unwrap_or(default_radius),
    })
}

fn parse_header(v: &Value, line: usize) -> Result<TraceHeader, ReplayError> {
    let sensors =
        v.get("sensors").ok_or_else(|| ReplayError { line, message: "header: missing `sensors`".into() })?;
    let beams = sensors
        .get("beams")
        .and_then(Value::as_array)
        .ok_or_else(|| ReplayError { line, message: "header: missing array `sensors.beams`".into() })?
        .iter()
        .map(|b| {
            Ok(BeamSample {
                angle: num(b, "angle", line)?,
                mount_x: opt_num(b, "mount_x").unwrap_or(0.0),
                mount_y: opt_num(b, "mount_y").unwrap_or(0.0),
                range: None,
            })
        })
        .collect::<Result<Vec<_>, ReplayError>>()?;
    let max_range = opt_num(sensors, "max_range").unwrap_or(f64::INFINITY);
    let mut circles = Vec::new();
    let mut walls = Vec::new();
    if let Some(obs) = v.get("static_obstacles").and_then(Value::as_array) {
        for o in obs {
            if let (Some(x1), Some(y1), Some(x2), Some(y2)) =
                (opt_num(o, "x1"), opt_num(o, "y1"), opt_num(o, "x2"), opt_num(o, "y2"))
            {
                walls.push(Wall { x1, y1, x2, y2, thickness: opt_num(o, "thickness").unwrap_or(0.05) });
            } else if o.get("x").is_some() {
                circles.push(circle(o, line, 0.2)?);
            }
        }
    }
    let target = match v.get("target") {
        Some(t) if t.is_object() => Some(circle(t, line, 0.1)?),
        _ => None,
    };
    let workspace = v.get("workspace").and_then(|w| {
        Some((opt_num(w, "x_min")?, opt_num(w, "x_max")?, opt_num(w, "y_min")?, opt_num(w, "y_max")?))
    });
    let start = v.get("start").and_then(|s| Some((opt_num(s, "x")?, opt_num(s, "y")?)));
    Ok(TraceHeader { beams, max_range, circles, walls, target, workspace, start })
}

fn parse_step(v: &Value, line: usize, beams: usize) -> Result<TraceStep, ReplayError> {
    let ranges = v
        .get("ranges")
        .and_then(Value::as_array)
        .ok_or_else(|| ReplayError { line, message: "step: missing array `ranges`".into() })?
        .iter()
        .map(Value::as_f64)
        .collect::<Vec<_>>();
    if ranges.len() != beams {
        return Err(ReplayError {
            line,
            message: format!("step: `ranges` has {} values, header has {beams} beams", ranges.len()),
        });
    }
    let dynamic = match v.get("dynamic").and_then(Value::as_array) {
        Some(a) => a.iter().map(|d| circle(d, line, 0.2)).collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    Ok(TraceStep {
        t: opt_num(v, "t").unwrap_or(0.0),
        x: num(v, "x", line)?,
        y: num(v, "y", line)?,
        yaw: num(v, "yaw", line)?,
        ranges,
        dynamic,
    })
}

/// Parses a whole JSON Lines trace. Empty lines are skipped; the outcome line is skipped.
pub fn parse_trace(text: &str) -> Result<Trace, ReplayError> {
    let mut header: Option<TraceHeader> = None;
    let mut steps = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let v: Value =
            serde_json::from_str(raw).map_err(|e| ReplayError { line, message: format!("not JSON: {e}") })?;
        let kind = v.get("type").and_then(Value::as_str);
        if kind == Some("outcome") || v.get("outcome").is_some() {
            continue;
        }
        match &header {
            None => header = Some(parse_header(&v, line)?),
            Some(h) => steps.push(parse_step(&v, line, h.beams.len())?),
        }
    }
    let header = header.ok_or(ReplayError { line: 0, message: "empty trace (no header line)".into() })?;
    Ok(Trace { header, steps })
}

impl Trace {
    /// Fills `out` (length = number of beams) with the beams and the readings of step `k`.
    /// Readings beyond the header's max range are treated as no return.
    pub fn beams_at(&self, k: usize, out: &mut [BeamSample]) {
        let s = &self.steps[k];
        for ((o, b), r) in out.iter_mut().zip(&self.header.beams).zip(&s.ranges) {
            *o = BeamSample { range: r.filter(|d| *d <= self.header.max_range), ..*b };
        }
    }

    /// Target position, if the header has one.
    pub fn target_xy(&self) -> Option<(f64, f64)> {
        self.header.target.map(|t| (t.x, t.y))
    }
}

/// Which steps of a replay are written: every `every`-th (0 = none) and the listed ones.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StepSelection {
    /// Write every k-th step (0-based step index; 0 = only `steps`).
    pub every: usize,
    /// Also write these step indices.
    pub steps: Vec<usize>,
}

impl StepSelection {
    /// Whether step `k` is written.
    pub fn contains(&self, k: usize) -> bool {
        (self.every > 0 && k.is_multiple_of(self.every)) || self.steps.contains(&k)
    }
}

/// One written step of a replay, handed to the caller (e.g. to draw a panel).
#[derive(Debug)]
pub struct ReplayFrame<'a> {
    /// 0-based step index.
    pub index: usize,
    /// The trace's step line.
    pub step: &'a TraceStep,
    /// Positions (x, y) of every step so far, this one included (m).
    pub path: &'a [(f64, f64)],
    /// G, n x n row-major (see [`GridMap::full_grid`]).
    pub grid: &'a [f32],
    /// The map after this step (g is `map.features()`).
    pub map: &'a GridMap,
}

/// Why a replay failed.
#[derive(Debug)]
pub enum ReplayRunError {
    /// The trace has no step lines.
    NoSteps,
    /// The grid configuration is invalid.
    Grid(GridError),
    /// An NPY file could not be written.
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl std::fmt::Display for ReplayRunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReplayRunError::NoSteps => write!(f, "the trace has no step lines"),
            ReplayRunError::Grid(e) => write!(f, "{e}"),
            ReplayRunError::Io { path, .. } => write!(f, "writing {}", path.display()),
        }
    }
}

impl std::error::Error for ReplayRunError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ReplayRunError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Rebuilds the grid map from `trace`: reset at the first step's pose, stepped once per
/// step line. For each selected step it writes `G_{k:06}.npy` (n x n) and `g_{k:06}.npy`
/// (m x m) to `out` (which must exist) and then calls `on_frame`. Returns the number of
/// steps written.
pub fn replay<E: From<ReplayRunError>>(
    trace: &Trace,
    cfg: GridConfig,
    select: &StepSelection,
    out: &Path,
    mut on_frame: impl FnMut(&ReplayFrame<'_>) -> Result<(), E>,
) -> Result<usize, E> {
    if trace.steps.is_empty() {
        return Err(ReplayRunError::NoSteps.into());
    }
    let (n, m) = (cfg.n, cfg.reduce_to);
    let mut map = GridMap::new(cfg).map_err(ReplayRunError::Grid)?;
    let mut grid = vec![0.0f32; n * n];
    let mut beams =
        vec![BeamSample { angle: 0.0, mount_x: 0.0, mount_y: 0.0, range: None }; trace.header.beams.len()];
    let mut path = Vec::with_capacity(trace.steps.len());
    let target = trace.target_xy();
    let mut written = 0;
    for (k, s) in trace.steps.iter().enumerate() {
        if k == 0 {
            map.reset(s.x, s.y, s.yaw);
        }
        trace.beams_at(k, &mut beams);
        map.step(s.x, s.y, s.yaw, &beams, target);
        path.push((s.x, s.y));
        if !select.contains(k) {
            continue;
        }
        map.full_grid(&mut grid);
        let write = |name: String, data: &[f32], side: usize| {
            let p = out.join(name);
            npy::write_f32(&p, data, &[side, side]).map_err(|source| ReplayRunError::Io { path: p, source })
        };
        write(format!("G_{k:06}.npy"), &grid, n)?;
        write(format!("g_{k:06}.npy"), map.features(), m)?;
        on_frame(&ReplayFrame { index: k, step: s, path: &path, grid: &grid, map: &map })?;
        written += 1;
    }
    Ok(written)
}
