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
use crate::link::{LinkError, LinkStats, VehicleInfo, VehicleLink};
use crate::sim_vehicle::{RangeSample, StateEstimate, VehicleCommand};
use crate::trace::FlightTraceWriter;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use trinav_core::{wrap_angle, ConfigError, Planner, PlannerInput, Pose2, RangeReading, Vec2};
use trinav_sim::{
    DynamicsKind, FinalState, RangeSensor, RayCaster, Scenario, Sim, SimOptions, StepRecord, Termination,
    TraceHeader, TraceOutcome, World,
};

/// The landing is down when the estimate is this close above the final setpoint (m).
const LAND_DOWN_M: f64 = 0.03;
/// Longest hold at the final landing setpoint before the motors are stopped anyway (s).
const LAND_SETTLE_S: f64 = 2.0;

/// While navigating, an altitude below this fraction of the scenario's means the vehicle
/// is down.
const DOWN_FRACTION: f64 = 0.3;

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

    fn hover_first(&self) -> bool {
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

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Takeoff { z_sp: f64, since: f64 },
    Navigate { since: f64 },
    Hover { until: f64, z: f64 },
    Land { z_sp: f64, settle_since: Option<f64> },
    DryRun { since: f64 },
}

impl Phase {
    fn name(&self) -> &'static str {
        match self {
            Phase::Takeoff { .. } => "takeoff",
            Phase::Navigate { .. } => "navigate",
            Phase::Hover { .. } => "hover",
            Phase::Land { .. } => "land",
            Phase::DryRun { .. } => "dry_run",
        }
    }
}

#[derive(Serialize)]
struct StepExtra {
    phase: &'static str,
    host_t: f64,
    cmd: Option<CmdJson>,
    age_state_s: Option<f64>,
    age_ranges_s: Option<f64>,
    ranges_mm: Option<[u16; 3]>,
    vbat: Option<f64>,
}

#[derive(Serialize)]
struct CmdJson {
    kind: &'static str,
    vx: f64,
    vy: f64,
    yaw_rate_deg_s: f64,
    z: f64,
}

fn cmd_json(c: &VehicleCommand) -> CmdJson {
    match *c {
        VehicleCommand::Hover { vx, vy, yaw_rate_deg_s, z } => {
            CmdJson { kind: "hover", vx, vy, yaw_rate_deg_s, z }
        }
        VehicleCommand::Stop => CmdJson { kind: "stop", vx: 0.0, vy: 0.0, yaw_rate_deg_s: 0.0, z: 0.0 },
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
    let (mut state, mut ranges) = first_telemetry(link, cfg)?;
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
    let mut trace = match &mission.trace {
        Some(p) => {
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
                vehicle: &info,
                config: cfg,
                dry_run: mission.dry_run,
                frame:
                    "poses are the state estimate mapped to the scenario frame (start = Flow deck origin); \
                        dynamic[] and clearances come from the scenario's known obstacles",
            };
            w.line("header", &header, &extra).map_err(terr)?;
            Some((w, p.clone()))
        }
        None => None,
    };

    let mut world = World::new(sc.workspace, &sc.obstacles);
    let statics: Vec<_> = sc.obstacles.iter().filter(|o| !o.is_dynamic()).cloned().collect();
    let static_world = World::new(sc.workspace, &statics);
    let dyn_idx: Vec<usize> =
        sc.obstacles.iter().enumerate().filter(|(_, o)| o.is_dynamic()).map(|(i, _)| i).collect();
    let v = sc.vehicle;
    let dt = v.dt;
    let max_nav = cfg.max_time_s.unwrap_or(sc.episode.max_steps as f64 * dt);
    let start = sc.start.pose();
    planner.reset();

    let t0 = link.now();
    let mut last_state_rx = t0;
    let mut last_range_rx = t0;
    let mut phase =
        if mission.dry_run { Phase::DryRun { since: t0 } } else { Phase::Takeoff { z_sp: 0.0, since: t0 } };
    log(&format!(
        "{} on {}: {}",
        if mission.dry_run { "dry run" } else { "takeoff" },
        link.describe(),
        phase.name()
    ));
    let mut end: Option<(EndReason, String)> = None;
    let mut link_lost: Option<String> = None;
    let mut no_return_since = [None::<f64>; 3];
    let mut records = Vec::new();
    let mut prev_pose: Option<Pose2> = None;
    let mut stopped_at: Option<f64> = None;
    let mut landed = None;
    let mut k: u64 = 0;

    loop {
        k += 1;
        let tick = t0 + k as f64 * dt;
        link.wait_until(tick);
        match link.poll() {
            Ok(tel) => {
                let now = link.now();
                if let Some(s) = tel.state {
                    state = s;
                    last_state_rx = now;
                }
                if let Some(r) = tel.ranges {
                    ranges = r;
                    last_range_rx = now;
                }
            }
            Err(e) => {
                link_lost.get_or_insert_with(|| e.to_string());
            }
        }
        let now = link.now();
        let t = now - t0;
        world.set_time(t);
        let age_state = now - last_state_rx;
        let age_ranges = now - last_range_rx;
        let pose = world_pose(start, &state);
        let readings = readings_from_mm(&ranges.mm, sc.sensors.max_range);

        if let Some(since) = stopped_at {
            // After the stop: wait for a fresh altitude to tell whether it landed.
            if age_state < dt * 1.5 && now - since > dt {
                landed = Some(state.z < 0.15);
            }
            if landed.is_some() || now - since > 0.5 {
                break;
            }
            continue;
        }

        // Monitors (airborne phases only; landing always runs to the end).
        let airborne = matches!(phase, Phase::Takeoff { .. } | Phase::Navigate { .. } | Phase::DryRun { .. });
        if airborne && end.is_none() {
            let fresh = |age: f64| age <= cfg.stale_after_s;
            let abort = if stop.load(Ordering::Relaxed) {
                Some((EndReason::UserStop, "stop requested (Ctrl-C or a key)".to_string()))
            } else if let Some(m) = &link_lost {
                Some((EndReason::LinkLost, m.clone()))
            } else if !fresh(age_state) && !fresh(age_ranges) {
                Some((EndReason::LinkLost, format!("no telemetry for {age_state:.2} s")))
            } else if !fresh(age_state) {
                Some((EndReason::StaleState, format!("state log {age_state:.2} s old")))
            } else if !fresh(age_ranges) {
                Some((EndReason::StaleRanges, format!("range log {age_ranges:.2} s old")))
            } else if state.vbat < cfg.land_battery_v && !mission.dry_run {
                Some((
                    EndReason::LowBattery,
                    format!("battery {:.2} V < {:.2} V", state.vbat, cfg.land_battery_v),
                ))
            } else {
                None
            };
            let abort = abort.or_else(|| {
                let Phase::Navigate { since } = phase else {
                    if let Phase::Takeoff { since, .. } = phase {
                        if now - since > cfg.takeoff_timeout_s {
                            return Some((
                                EndReason::TakeoffFailed,
                                format!("altitude {:.2} m after {:.1} s", state.z, now - since),
                            ));
                        }
                    }
                    if let Phase::DryRun { since } = phase {
                        if now - since >= max_nav {
                            return Some((EndReason::DryRun, format!("{max_nav:.1} s of commands printed")));
                        }
                    }
                    return None;
                };
                if state.z < DOWN_FRACTION * v.altitude {
                    return Some((
                        EndReason::VehicleDown,
                        format!("altitude {:.2} m while navigating", state.z),
                    ));
                }
                beam_fault(&static_world, sc, cfg, pose, &readings, now, &mut no_return_since)
                    .map(|b| {
                        (
                            EndReason::BeamFault,
                            format!("beam {b} reads no return where the known world has a surface"),
                        )
                    })
                    .or_else(|| {
                        let d = (pose.position() - target.position()).norm();
                        (d <= target.radius)
                            .then(|| (EndReason::TargetReached, format!("{d:.3} m from the target")))
                    })
                    .or_else(|| {
                        geofence(sc, cfg, pose)
                            .map(|m| (EndReason::Geofence, format!("predicted {m:.2} m from the edge")))
                    })
                    .or_else(|| {
                        (now - since >= max_nav)
                            .then(|| (EndReason::Timeout, format!("{max_nav:.1} s navigating")))
                    })
            });
            if let Some((reason, detail)) = abort {
                log(&format!("t={t:.2} s: {reason}: {detail}"));
                phase = match phase {
                    Phase::DryRun { .. } => {
                        end = Some((reason, detail));
                        break;
                    }
                    _ if reason == EndReason::VehicleDown => {
                        stopped_at = Some(now);
                        if let Err(e) = link.send(VehicleCommand::Stop) {
                            link_lost.get_or_insert_with(|| e.to_string());
                        }
                        end = Some((reason, detail));
                        continue;
                    }
                    _ if reason.hover_first() && cfg.hover_before_land_s > 0.0 => {
                        Phase::Hover { until: now + cfg.hover_before_land_s, z: v.altitude }
                    }
                    _ => Phase::Land {
                        z_sp: if fresh(age_state) { state.z.min(v.altitude) } else { v.altitude },
                        settle_since: None,
                    },
                };
                end = Some((reason, detail));
            }
        }

        // Command for this tick.
        let mut r_cmd = 0.0;
        let mut plan_time_s = 0.0;
        let cmd = match phase {
            Phase::Takeoff { z_sp, since } => {
                let z_sp = (z_sp + cfg.takeoff_speed_m_s * dt).min(v.altitude);
                phase = if z_sp >= v.altitude
                    && (state.z - v.altitude).abs() < 0.05
                    && age_state <= cfg.stale_after_s
                {
                    log(&format!("t={t:.2} s: at {:.2} m, navigating", state.z));
                    Phase::Navigate { since: now }
                } else {
                    Phase::Takeoff { z_sp, since }
                };
                Some(VehicleCommand::Hover { vx: 0.0, vy: 0.0, yaw_rate_deg_s: 0.0, z: z_sp })
            }
            Phase::Navigate { .. } | Phase::DryRun { .. } => {
                let inp = PlannerInput {
                    t,
                    step: records.len(),
                    pose,
                    ranges: &readings,
                    beams: &sc.sensors.beams,
                    max_range: sc.sensors.max_range,
                    target: target.position(),
                    speed: v.speed,
                    r_min: v.r_min,
                    r_max: v.r_max,
                    dt,
                    oracle: None,
                };
                let c0 = std::time::Instant::now();
                r_cmd = planner.plan(&inp);
                plan_time_s = c0.elapsed().as_secs_f64();
                if !r_cmd.is_finite() {
                    log(&format!("t={t:.2} s: planner returned {r_cmd}; hovering, then landing"));
                    end = Some((EndReason::PlannerError, format!("command {r_cmd}")));
                    phase = Phase::Hover { until: now + cfg.hover_before_land_s, z: v.altitude };
                    Some(VehicleCommand::Hover { vx: 0.0, vy: 0.0, yaw_rate_deg_s: 0.0, z: v.altitude })
                } else {
                    let r = r_cmd.clamp(v.r_min, v.r_max);
                    let c = VehicleCommand::Hover {
                        vx: v.speed,
                        vy: 0.0,
                        yaw_rate_deg_s: r.to_degrees(),
                        z: v.altitude,
                    };
                    if matches!(phase, Phase::DryRun { .. }) {
                        log(&format!(
                            "t={t:.2} pose ({:.2}, {:.2}, {:.0} deg) ranges {:?} mm -> vx {:.2} m/s, yaw rate {:.1} deg/s, z {:.2} m (not sent)",
                            pose.x, pose.y, pose.yaw.to_degrees(), ranges.mm, v.speed, r.to_degrees(), v.altitude
                        ));
                        None
                    } else {
                        Some(c)
                    }
                }
            }
            Phase::Hover { until, z } => {
                if now >= until {
                    phase = Phase::Land { z_sp: z, settle_since: None };
                }
                Some(VehicleCommand::Hover { vx: 0.0, vy: 0.0, yaw_rate_deg_s: 0.0, z })
            }
            Phase::Land { z_sp, settle_since } => {
                let z_sp = (z_sp - cfg.land_speed_m_s * dt).max(cfg.land_final_z_m);
                // The altitude lags the ramp: hold the final setpoint until the estimate is
                // down (or LAND_SETTLE_S passes without it, e.g. with no telemetry), then stop
                // the motors, so they never stop with the vehicle in the air.
                let settle_since =
                    if z_sp <= cfg.land_final_z_m { Some(settle_since.unwrap_or(now)) } else { None };
                let down = age_state <= cfg.stale_after_s && state.z < cfg.land_final_z_m + LAND_DOWN_M;
                if settle_since.is_some_and(|s| down || now - s >= LAND_SETTLE_S) {
                    stopped_at = Some(now);
                    Some(VehicleCommand::Stop)
                } else {
                    phase = Phase::Land { z_sp, settle_since };
                    Some(VehicleCommand::Hover { vx: 0.0, vy: 0.0, yaw_rate_deg_s: 0.0, z: z_sp })
                }
            }
        };
        if let Some(c) = cmd {
            if let Err(e) = link.send(c) {
                link_lost.get_or_insert_with(|| e.to_string());
            }
        }
        if matches!(cmd, Some(VehicleCommand::Stop)) {
            log(&format!("t={t:.2} s: motors stopped"));
        }

        // The step record (world frame, known obstacles).
        let speed = prev_pose.map_or(0.0, |p: Pose2| (pose.position() - p.position()).norm() / dt);
        let r_est = prev_pose.map_or(0.0, |p: Pose2| wrap_angle(pose.yaw - p.yaw) / dt);
        prev_pose = Some(pose);
        let cl = world.clearance(pose.position());
        let dynamic = trinav_sim::episode::dynamic_snapshot(&world, &dyn_idx);
        let rec = StepRecord {
            step: records.len(),
            t,
            x: pose.x,
            y: pose.y,
            z: state.z,
            yaw: pose.yaw,
            u: speed,
            r_cmd,
            r: r_est,
            ranges: readings.to_vec(),
            dynamic,
            energy_j: 0.0,
            plan_time_s,
            clearance_centre: cl.map(|c| c.0),
            clearance_surface: cl.map(|c| c.1),
        };
        if let Some((w, p)) = trace.as_mut() {
            let extra = StepExtra {
                phase: phase.name(),
                host_t: now,
                cmd: cmd.as_ref().map(cmd_json),
                age_state_s: Some(age_state),
                age_ranges_s: Some(age_ranges),
                ranges_mm: Some(ranges.mm),
                vbat: Some(state.vbat),
            };
            w.line("step", &rec, &extra).map_err(|source| FlightError::Trace { path: p.clone(), source })?;
        }
        records.push(rec);
    }

    let (end_reason, detail) = end.unwrap_or((EndReason::UserStop, String::new()));
    let stats = link.stats();
    let summary = FlightSummary { end_reason, detail, landed, records, stats, info };
    log(&format!(
        "ended: {} ({}); landed: {}",
        summary.end_reason,
        summary.detail,
        summary.landed.map_or("unknown (no telemetry)", |l| if l { "yes" } else { "NO" })
    ));
    if let Some((mut w, p)) = trace {
        let terr = |source| FlightError::Trace { path: p.clone(), source };
        let last = summary.records.last();
        let fs = FinalState {
            t: last.map_or(0.0, |r| r.t),
            x: last.map_or(start.x, |r| r.x),
            y: last.map_or(start.y, |r| r.y),
            z: last.map_or(0.0, |r| r.z),
            yaw: last.map_or(start.yaw, |r| r.yaw),
        };
        let outcome = TraceOutcome {
            termination: summary.end_reason.termination(),
            steps: summary.records.len(),
            energy_j: 0.0,
            path_length_m: summary.path_length(),
            final_state: fs,
            contact: None,
        };
        #[derive(Serialize)]
        struct OutcomeExtra<'a> {
            end_reason: EndReason,
            detail: &'a str,
            landed: Option<bool>,
            link: LinkStats,
        }
        let extra = OutcomeExtra {
            end_reason: summary.end_reason,
            detail: &summary.detail,
            landed: summary.landed,
            link: summary.stats,
        };
        w.line("outcome", &outcome, &extra).map_err(terr)?;
        w.finish().map_err(terr)?;
    }
    Ok(summary)
}

/// The Multi-ranger geometry: front, left, right.
fn check_beams(sc: &Scenario) -> Result<(), ConfigError> {
    let b = &sc.sensors.beams;
    let want = [0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2];
    if b.len() != 3 || b.iter().zip(want).any(|(b, w)| (b.angle - w).abs() > 1e-6) {
        return Err(ConfigError::new(
            "sensors.beams",
            "a flight reads the Multi-ranger's front, left and right beams: the scenario must have exactly \
             three beams at 0, +pi/2, -pi/2 rad",
        ));
    }
    Ok(())
}

fn preflight_info(info: &VehicleInfo) -> Result<(), FlightError> {
    if !SUPPORTED_PROTOCOLS.contains(&info.protocol_version) {
        return Err(FlightError::Preflight(format!(
            "the firmware speaks CRTP protocol version {}; trinav fly needs {} to {} (crazyflie-firmware 2026.04 or \
             newer): update the firmware",
            info.protocol_version,
            SUPPORTED_PROTOCOLS.start(),
            SUPPORTED_PROTOCOLS.end()
        )));
    }
    let mut missing = Vec::new();
    if !info.multiranger {
        missing.push("the Multi-ranger deck (deck.bcMultiranger = 0)");
    }
    if !info.flow_deck {
        missing.push("the Flow deck v2 (deck.bcFlow2 = 0)");
    }
    if !missing.is_empty() {
        return Err(FlightError::Preflight(format!(
            "{} not detected: attach the deck(s) and power-cycle the vehicle",
            missing.join(" and ")
        )));
    }
    Ok(())
}

fn first_telemetry(
    link: &mut dyn VehicleLink,
    cfg: &FlightConfig,
) -> Result<(StateEstimate, RangeSample), FlightError> {
    let t0 = link.now();
    let (mut state, mut ranges) = (None, None);
    while state.is_none() || ranges.is_none() {
        if link.now() - t0 > cfg.telemetry_timeout_s {
            return Err(FlightError::Preflight(format!(
                "no {} telemetry within {} s (telemetry_timeout_s)",
                if state.is_none() { "state-estimate" } else { "range" },
                cfg.telemetry_timeout_s
            )));
        }
        let tel = link.poll()?;
        state = tel.state.or(state);
        ranges = tel.ranges.or(ranges);
        let t = link.now() + 0.02;
        link.wait_until(t);
    }
    Ok((state.expect("loop exits with a state"), ranges.expect("loop exits with ranges")))
}

fn preflight_state(sc: &Scenario, cfg: &FlightConfig, s: &StateEstimate) -> Result<(), FlightError> {
    if s.vbat < cfg.min_battery_v {
        return Err(FlightError::Preflight(format!(
            "battery at {:.2} V, below min_battery_v = {:.2} V: charge it",
            s.vbat, cfg.min_battery_v
        )));
    }
    let d = s.x.hypot(s.y);
    let yaw = s.yaw_deg.to_radians();
    if d > cfg.start_tolerance_m || yaw.abs() > cfg.start_tolerance_yaw {
        return Err(FlightError::Preflight(format!(
            "the vehicle's estimate is ({:.2} m, {:.2} m, {:.1} deg) from where its Flow deck booted; the scenario's \
             start ({:.2}, {:.2}, {:.1} deg) maps onto that boot pose, so the vehicle is {d:.2} m / {:.1} deg away \
             from it (start_tolerance_m = {}, start_tolerance_yaw = {} rad): place it at the start, facing the \
             start yaw, and power-cycle it",
            s.x,
            s.y,
            s.yaw_deg,
            sc.start.x,
            sc.start.y,
            sc.start.yaw.to_degrees(),
            yaw.abs().to_degrees(),
            cfg.start_tolerance_m,
            cfg.start_tolerance_yaw
        )));
    }
    if s.z > 0.15 {
        return Err(FlightError::Preflight(format!(
            "the vehicle reports z = {:.2} m: is it already flying?",
            s.z
        )));
    }
    Ok(())
}

/// A beam that has read no return for `beam_fault_after_s` while the known static world
/// puts a surface well inside max range along it.
fn beam_fault(
    statics: &World,
    sc: &Scenario,
    cfg: &FlightConfig,
    pose: Pose2,
    readings: &[RangeReading; 3],
    now: f64,
    since: &mut [Option<f64>; 3],
) -> Option<usize> {
    let c = sc.sensors.max_range;
    for (i, beam) in sc.sensors.beams.iter().enumerate().take(3) {
        let (o, d) = RangeSensor::beam_ray(&pose, beam);
        let expected = statics.cast(o, d, c);
        let suspicious = readings[i].is_none() && expected.is_some_and(|e| e < c - cfg.beam_fault_margin_m);
        if suspicious {
            let s = *since[i].get_or_insert(now);
            if now - s >= cfg.beam_fault_after_s {
                return Some(i);
            }
        } else {
            since[i] = None;
        }
    }
    None
}

/// Distance to the edge of the position predicted `geofence_lookahead_s` ahead, when it is
/// below the margin.
fn geofence(sc: &Scenario, cfg: &FlightConfig, pose: Pose2) -> Option<f64> {
    let w = &sc.workspace;
    let ahead = pose.position() + Vec2::from_angle(pose.yaw) * (sc.vehicle.speed * cfg.geofence_lookahead_s);
    let edge = |p: Vec2| (p.x - w.x_min).min(w.x_max - p.x).min(p.y - w.y_min).min(w.y_max - p.y);
    let m = edge(pose.position()).min(edge(ahead));
    (m < cfg.geofence_margin_m).then_some(m)
}
