//! The flight loop: connect checks -> takeoff -> navigate -> land, at the scenario's
//! control period (10 Hz), with the safety monitors of SPEC 12.
//!
//! Frames: the Flow deck's estimate starts at (0, 0, yaw 0) where the vehicle booted. The
//! scenario's start pose is that boot pose, so a world pose is
//! `start.body_to_world(estimate)` and `start.yaw + estimate.yaw`. The check before takeoff
//! refuses to fly when the estimate is not near zero (the vehicle was moved after boot).
//!
//! Monitors, checked every tick while airborne (the first that fires ends the flight):
//! Ctrl-C / keypress (the `stop` flag), link loss, stale state or range log
//! ([`FlightConfig::stale_after_s`]: hover, then land), low battery, a beam that reads no
//! return where the known walls must be seen, the target reached, the geofence, the time
//! limit. Commands are hover setpoints `(u, 0, r in deg/s CCW, altitude)`.

use crate::config::FlightConfig;
use crate::flight_loop::Flight;
use crate::link::{LinkError, LinkStats, VehicleInfo, VehicleLink};
use crate::preflight::{check_beams, first_telemetry, preflight_info, preflight_state};
use crate::sim_vehicle::StateEstimate;
use crate::trace::FlightTraceWriter;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use trinav_core::{wrap_angle, ConfigError, Planner, Pose2, RangeReading, Vec2};
use trinav_sim::{DynamicsKind, Scenario, Sim, SimOptions, StepRecord, Termination, TraceHeader};

/// Protocol versions the flight loop accepts (those crazyflie-lib 0.8 speaks).
pub const SUPPORTED_PROTOCOLS: std::ops::RangeInclusive<u8> = 12..=13;

/// Why a flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Within the target's capture radius.
    TargetReached,
    /// The predicted position came within the margin of the workspace edge.
    Geofence,
    /// The link reported loss, or no log block was heard from.
    LinkLost,
    /// The state log went stale while ranges still arrived.
    StaleState,
    /// The range log went stale while the state still arrived.
    StaleRanges,
    /// A beam read no return where the known walls must be seen.
    BeamFault,
    /// Battery below the landing threshold.
    LowBattery,
    /// Ctrl-C or a keypress.
    UserStop,
    /// The planner returned a non-finite command.
    PlannerError,
    /// The altitude was not reached in time.
    TakeoffFailed,
    /// The estimate dropped near the floor while navigating: the vehicle is down (on a
    /// real flight most likely a collision; the motors are stopped at once).
    VehicleDown,
    /// The time limit.
    Timeout,
    /// `--dry-run` finished (nothing was armed).
    DryRun,
}

impl EndReason {
    /// snake_case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::TargetReached => "target_reached",
            Self::Geofence => "geofence",
            Self::LinkLost => "link_lost",
            Self::StaleState => "stale_state",
            Self::StaleRanges => "stale_ranges",
            Self::BeamFault => "beam_fault",
            Self::LowBattery => "low_battery",
            Self::UserStop => "user_stop",
            Self::PlannerError => "planner_error",
            Self::TakeoffFailed => "takeoff_failed",
            Self::VehicleDown => "vehicle_down",
            Self::Timeout => "timeout",
            Self::DryRun => "dry_run",
        }
    }

    /// The trace's `termination` (its four values): success, exit (the geofence),
    /// collision (the vehicle went down), or timeout for every other ending (a failure for
    /// the success rate).
    pub fn termination(&self) -> Termination {
        match self {
            Self::TargetReached => Termination::Success,
            Self::Geofence => Termination::Exit,
            Self::VehicleDown => Termination::Collision,
            _ => Termination::Timeout,
        }
    }

    pub(crate) fn hover_first(&self) -> bool {
        matches!(
            self,
            Self::LinkLost | Self::StaleState | Self::StaleRanges | Self::PlannerError | Self::BeamFault
        )
    }
}

impl std::fmt::Display for EndReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Errors before takeoff (nothing was armed) or of the trace file.
#[derive(Debug, thiserror::Error)]
pub enum FlightError {
    /// A setting is out of range.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// A check before takeoff failed; the vehicle was not armed.
    #[error("not taking off: {0}")]
    Preflight(String),
    /// The link failed before takeoff.
    #[error("not taking off: {0}")]
    Link(#[from] LinkError),
    /// The trace could not be written.
    #[error("trace {path}")]
    Trace {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

/// What to fly.
pub struct Mission<'a> {
    /// The known world: workspace, start (= the Flow deck's origin), targets, obstacles.
    pub scenario: &'a Scenario,
    /// Which target.
    pub target_index: usize,
    /// Connect and print commands, never arm.
    pub dry_run: bool,
    /// Write the trace here.
    pub trace: Option<PathBuf>,
}

/// The result of a flight.
#[derive(Debug, Clone)]
pub struct FlightSummary {
    /// Why it ended.
    pub end_reason: EndReason,
    /// Detail (which beam, how stale, ...).
    pub detail: String,
    /// The last fresh altitude after the stop was below 0.15 m (`None`: no telemetry to tell).
    pub landed: Option<bool>,
    /// One record per tick, in the trace's step format (world frame).
    pub records: Vec<StepRecord>,
    /// Link counters.
    pub stats: LinkStats,
    /// The vehicle's report before takeoff.
    pub info: VehicleInfo,
}

impl FlightSummary {
    /// Distance flown (m) over the recorded poses.
    pub fn path_length(&self) -> f64 {
        self.records.windows(2).map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y)).sum()
    }
}

/// Converts Multi-ranger millimetres to readings: 32767 (or beyond `max_range`) is no
/// return.
pub fn readings_from_mm(mm: &[u16; 3], max_range: f64) -> [RangeReading; 3] {
    mm.map(|v| {
        let d = v as f64 / 1000.0;
        (v < crate::crtp::RANGE_NO_RETURN_MM && d <= max_range).then_some(d)
    })
}

/// The scenario world pose of a boot-frame estimate.
pub fn world_pose(start: Pose2, e: &StateEstimate) -> Pose2 {
    let p = start.body_to_world(Vec2::new(e.x, e.y));
    Pose2::new(p.x, p.y, wrap_angle(start.yaw + e.yaw_deg.to_radians()))
}

/// Flies `mission` with `planner` over `link`. Returns `Err` only when nothing was armed
/// (bad settings, a failed check before takeoff) or the trace could not be written; every
/// flight that took off returns its summary, whatever ended it.
pub fn fly(
    link: &mut dyn VehicleLink,
    planner: &mut dyn Planner,
    mission: &Mission<'_>,
    cfg: &FlightConfig,
    stop: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<FlightSummary, FlightError> {
    cfg.validate()?;
    let sc = mission.scenario;
    sc.validate().map_err(|e| ConfigError::new(e.field().unwrap_or("scenario"), e.to_string()))?;
    let target = *sc.targets.get(mission.target_index).ok_or_else(|| {
        ConfigError::new(
            "target",
            format!("index {} but the scenario has {} target(s)", mission.target_index, sc.targets.len()),
        )
    })?;
    check_beams(sc)?;
    let info = link.info();
    preflight_info(&info)?;
    let (state, ranges) = first_telemetry(link, cfg)?;
    preflight_state(sc, cfg, &state)?;
    if stop.load(Ordering::Relaxed) {
        return Err(FlightError::Preflight("stop requested (Ctrl-C or a key) before takeoff".into()));
    }
    let header_sim = Sim::new(
        sc,
        mission.target_index,
        &SimOptions { dynamics: DynamicsKind::Quadrotor, sensor_noise: true, seed: 0 },
    )
    .map_err(|e| ConfigError::new("scenario", e.to_string()))?;
    let header = TraceHeader::new(&header_sim, &planner.name());
    let trace = open_trace(mission, link, &info, cfg, &header)?;
    planner.reset();
    let mut flight = Flight::new(link, planner, mission, cfg, target, (state, ranges), trace);
    log(&format!(
        "{} on {}: {}",
        if mission.dry_run { "dry run" } else { "takeoff" },
        flight.link.describe(),
        flight.phase.name()
    ));
    flight.run(stop, log)?;
    flight.finish(info, log)
}

/// Opens the trace of `mission`, if it asks for one, and writes its header: the
/// simulator's header plus the link, the vehicle, the settings and the frame.
fn open_trace(
    mission: &Mission<'_>,
    link: &dyn VehicleLink,
    info: &VehicleInfo,
    cfg: &FlightConfig,
    header: &TraceHeader,
) -> Result<Option<(FlightTraceWriter, PathBuf)>, FlightError> {
    let Some(p) = &mission.trace else { return Ok(None) };
    let terr = |source| FlightError::Trace { path: p.clone(), source };
    let mut w = FlightTraceWriter::create(p).map_err(terr)?;
    #[derive(Serialize)]
    struct HeaderExtra<'a> {
        link: String,
        vehicle: &'a VehicleInfo,
        config: &'a FlightConfig,
        dry_run: bool,
        frame: &'static str,
    }
    let extra = HeaderExtra {
        link: link.describe(),
        vehicle: info,
        config: cfg,
        dry_run: mission.dry_run,
        frame: "poses are the state estimate mapped to the scenario frame (start = Flow deck origin); \
                        dynamic[] and clearances come from the scenario's known obstacles",
    };
    w.line("header", header, &extra).map_err(terr)?;
    Ok(Some((w, p.clone())))
}
