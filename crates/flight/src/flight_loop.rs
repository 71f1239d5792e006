//! The flight loop itself: one tick per control period, from takeoff to the stop, with
//! the phases, the monitors that end a flight and the step records of the trace.

use crate::config::FlightConfig;
use crate::flight::{readings_from_mm, world_pose, EndReason, FlightError, FlightSummary, Mission};
use crate::link::{LinkStats, VehicleInfo, VehicleLink};
use crate::monitor::{beam_fault, geofence};
use crate::sim_vehicle::{RangeSample, StateEstimate, VehicleCommand};
use crate::trace::FlightTraceWriter;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use trinav_core::{wrap_angle, Planner, PlannerInput, Pose2, RangeReading};
use trinav_sim::{FinalState, Scenario, StepRecord, Target, TraceOutcome, World};

/// The landing is down when the estimate is this close above the final setpoint (m).
const LAND_DOWN_M: f64 = 0.03;
/// Longest hold at the final landing setpoint before the motors are stopped anyway (s).
const LAND_SETTLE_S: f64 = 2.0;

/// While navigating, an altitude below this fraction of the scenario's means the vehicle
/// is down.
const DOWN_FRACTION: f64 = 0.3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Phase {
    Takeoff { z_sp: f64, since: f64 },
    Navigate { since: f64 },
    Hover { until: f64, z: f64 },
    Land { z_sp: f64, settle_since: Option<f64> },
    DryRun { since: f64 },
}

impl Phase {
    pub(crate) fn name(&self) -> &'static str {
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

/// Where the vehicle is and what it reads at one tick.
struct Tick {
    /// Link clock (s).
    now: f64,
    /// Time since the loop started (s).
    t: f64,
    /// Age of the last state estimate and of the last range sample (s).
    age_state: f64,
    age_ranges: f64,
    pose: Pose2,
    readings: [RangeReading; 3],
}

/// What the loop does after a tick's safety checks.
enum Next {
    /// Send this tick's command.
    Command,
    /// Skip to the next tick (the motors were stopped).
    Skip,
    /// Leave the loop.
    End,
}

/// The loop's state from takeoff to the stop.
pub(crate) struct Flight<'a> {
    pub(crate) link: &'a mut dyn VehicleLink,
    planner: &'a mut dyn Planner,
    sc: &'a Scenario,
    cfg: &'a FlightConfig,
    dry_run: bool,
    target: Target,
    /// The known obstacles (moved to each tick's time), and the static ones alone (what a
    /// beam must see).
    world: World,
    static_world: World,
    dyn_idx: Vec<usize>,
    /// Longest navigation (s).
    max_nav: f64,
    start: Pose2,
    t0: f64,
    state: StateEstimate,
    ranges: RangeSample,
    last_state_rx: f64,
    last_range_rx: f64,
    pub(crate) phase: Phase,
    end: Option<(EndReason, String)>,
    link_lost: Option<String>,
    no_return_since: [Option<f64>; 3],
    records: Vec<StepRecord>,
    prev_pose: Option<Pose2>,
    stopped_at: Option<f64>,
    landed: Option<bool>,
    trace: Option<(FlightTraceWriter, PathBuf)>,
}

impl<'a> Flight<'a> {
    pub(crate) fn new(
        link: &'a mut dyn VehicleLink,
        planner: &'a mut dyn Planner,
        mission: &Mission<'a>,
        cfg: &'a FlightConfig,
        target: Target,
        (state, ranges): (StateEstimate, RangeSample),
        trace: Option<(FlightTraceWriter, PathBuf)>,
    ) -> Self {
        let sc = mission.scenario;
        let statics: Vec<_> = sc.obstacles.iter().filter(|o| !o.is_dynamic()).cloned().collect();
        let dyn_idx: Vec<usize> =
            sc.obstacles.iter().enumerate().filter(|(_, o)| o.is_dynamic()).map(|(i, _)| i).collect();
        let t0 = link.now();
        let phase = if mission.dry_run {
            Phase::DryRun { since: t0 }
        } else {
            Phase::Takeoff { z_sp: 0.0, since: t0 }
        };
        Flight {
            link,
            planner,
            sc,
            cfg,
            dry_run: mission.dry_run,
            target,
            world: World::new(sc.workspace, &sc.obstacles),
            static_world: World::new(sc.workspace, &statics),
            dyn_idx,
            max_nav: cfg.max_time_s.unwrap_or(sc.episode.max_steps as f64 * sc.vehicle.dt),
            start: sc.start.pose(),
            t0,
            state,
            ranges,
            last_state_rx: t0,
            last_range_rx: t0,
            phase,
            end: None,
            link_lost: None,
            no_return_since: [None; 3],
            records: Vec::new(),
            prev_pose: None,
            stopped_at: None,
            landed: None,
            trace,
        }
    }

    /// One tick every control period until the motors are stopped and the landing is
    /// told (or a dry run ends).
    pub(crate) fn run(&mut self, stop: &AtomicBool, log: &mut dyn FnMut(&str)) -> Result<(), FlightError> {
        let dt = self.sc.vehicle.dt;
        let mut k: u64 = 0;
        loop {
            k += 1;
            let tick = self.poll(self.t0 + k as f64 * dt);
            if let Some(since) = self.stopped_at {
                // After the stop: wait for a fresh altitude to tell whether it landed.
                if tick.age_state < dt * 1.5 && tick.now - since > dt {
                    self.landed = Some(self.state.z < 0.15);
                }
                if self.landed.is_some() || tick.now - since > 0.5 {
                    break;
                }
                continue;
            }
            match self.safety(&tick, stop, log) {
                Next::End => break,
                Next::Skip => continue,
                Next::Command => {}
            }
            let (cmd, r_cmd, plan_time_s) = self.command(&tick, log);
            if let Some(c) = cmd {
                self.send(c);
            }
            if matches!(cmd, Some(VehicleCommand::Stop)) {
                log(&format!("t={:.2} s: motors stopped", tick.t));
            }
            self.record(&tick, cmd, r_cmd, plan_time_s)?;
        }
        Ok(())
    }

    /// Waits for the tick at `until`, takes the latest telemetry, moves the known world.
    fn poll(&mut self, until: f64) -> Tick {
        self.link.wait_until(until);
        match self.link.poll() {
            Ok(tel) => {
                let now = self.link.now();
                if let Some(s) = tel.state {
                    self.state = s;
                    self.last_state_rx = now;
                }
                if let Some(r) = tel.ranges {
                    self.ranges = r;
                    self.last_range_rx = now;
                }
            }
            Err(e) => {
                self.link_lost.get_or_insert_with(|| e.to_string());
            }
        }
        let now = self.link.now();
        let t = now - self.t0;
        self.world.set_time(t);
        Tick {
            now,
            t,
            age_state: now - self.last_state_rx,
            age_ranges: now - self.last_range_rx,
            pose: world_pose(self.start, &self.state),
            readings: readings_from_mm(&self.ranges.mm, self.sc.sensors.max_range),
        }
    }

    /// A command to the vehicle; a failure to send counts as link loss.
    fn send(&mut self, c: VehicleCommand) {
        if let Err(e) = self.link.send(c) {
            self.link_lost.get_or_insert_with(|| e.to_string());
        }
    }

    /// The monitors (airborne phases only; landing always runs to the end): the first that
    /// fires ends the flight, through a hover and a landing or at once.
    fn safety(&mut self, tick: &Tick, stop: &AtomicBool, log: &mut dyn FnMut(&str)) -> Next {
        let airborne =
            matches!(self.phase, Phase::Takeoff { .. } | Phase::Navigate { .. } | Phase::DryRun { .. });
        if !airborne || self.end.is_some() {
            return Next::Command;
        }
        let Some((reason, detail)) = self.link_monitors(tick, stop).or_else(|| self.phase_monitors(tick))
        else {
            return Next::Command;
        };
        log(&format!("t={:.2} s: {reason}: {detail}", tick.t));
        let v = self.sc.vehicle;
        self.phase = match self.phase {
            Phase::DryRun { .. } => {
                self.end = Some((reason, detail));
                return Next::End;
            }
            _ if reason == EndReason::VehicleDown => {
                self.stopped_at = Some(tick.now);
                self.send(VehicleCommand::Stop);
                self.end = Some((reason, detail));
                return Next::Skip;
            }
            _ if reason.hover_first() && self.cfg.hover_before_land_s > 0.0 => {
                Phase::Hover { until: tick.now + self.cfg.hover_before_land_s, z: v.altitude }
            }
            _ => Phase::Land {
                z_sp: if tick.age_state <= self.cfg.stale_after_s {
                    self.state.z.min(v.altitude)
                } else {
                    v.altitude
                },
                settle_since: None,
            },
        };
        self.end = Some((reason, detail));
        Next::Command
    }

    /// Stop request, link loss, stale telemetry, low battery.
    fn link_monitors(&self, tick: &Tick, stop: &AtomicBool) -> Option<(EndReason, String)> {
        let cfg = self.cfg;
        let fresh = |age: f64| age <= cfg.stale_after_s;
        let (age_state, age_ranges) = (tick.age_state, tick.age_ranges);
        if stop.load(Ordering::Relaxed) {
            Some((EndReason::UserStop, "stop requested (Ctrl-C or a key)".to_string()))
        } else if let Some(m) = &self.link_lost {
            Some((EndReason::LinkLost, m.clone()))
        } else if !fresh(age_state) && !fresh(age_ranges) {
            Some((EndReason::LinkLost, format!("no telemetry for {age_state:.2} s")))
        } else if !fresh(age_state) {
            Some((EndReason::StaleState, format!("state log {age_state:.2} s old")))
        } else if !fresh(age_ranges) {
            Some((EndReason::StaleRanges, format!("range log {age_ranges:.2} s old")))
        } else if self.state.vbat < cfg.land_battery_v && !self.dry_run {
            Some((
                EndReason::LowBattery,
                format!("battery {:.2} V < {:.2} V", self.state.vbat, cfg.land_battery_v),
            ))
        } else {
            None
        }
    }

    /// What ends each phase: a takeoff that takes too long, a dry run's time; while
    /// navigating the vehicle down, a beam fault, the target, the geofence, the time limit.
    fn phase_monitors(&mut self, tick: &Tick) -> Option<(EndReason, String)> {
        let (cfg, sc, now, pose) = (self.cfg, self.sc, tick.now, tick.pose);
        let max_nav = self.max_nav;
        let Phase::Navigate { since } = self.phase else {
            if let Phase::Takeoff { since, .. } = self.phase {
                if now - since > cfg.takeoff_timeout_s {
                    return Some((
                        EndReason::TakeoffFailed,
                        format!("altitude {:.2} m after {:.1} s", self.state.z, now - since),
                    ));
                }
            }
            if let Phase::DryRun { since } = self.phase {
                if now - since >= max_nav {
                    return Some((EndReason::DryRun, format!("{max_nav:.1} s of commands printed")));
                }
            }
            return None;
        };
        if self.state.z < DOWN_FRACTION * sc.vehicle.altitude {
            return Some((
                EndReason::VehicleDown,
                format!("altitude {:.2} m while navigating", self.state.z),
            ));
        }
        let target = self.target;
        beam_fault(&self.static_world, sc, cfg, pose, &tick.readings, now, &mut self.no_return_since)
            .map(|b| {
                (
                    EndReason::BeamFault,
                    format!("beam {b} reads no return where the known world has a surface"),
                )
            })
            .or_else(|| {
                let d = (pose.position() - target.position()).norm();
                (d <= target.radius).then(|| (EndReason::TargetReached, format!("{d:.3} m from the target")))
            })
            .or_else(|| {
                geofence(sc, cfg, pose)
                    .map(|m| (EndReason::Geofence, format!("predicted {m:.2} m from the edge")))
            })
            .or_else(|| {
                (now - since >= max_nav).then(|| (EndReason::Timeout, format!("{max_nav:.1} s navigating")))
            })
    }

    /// The command of this tick and the phase it leads to; with the planner's raw command
    /// and its time (0 outside navigation).
    fn command(&mut self, tick: &Tick, log: &mut dyn FnMut(&str)) -> (Option<VehicleCommand>, f64, f64) {
        let (cfg, v, now) = (self.cfg, self.sc.vehicle, tick.now);
        let dt = v.dt;
        let hover = |z: f64| VehicleCommand::Hover { vx: 0.0, vy: 0.0, yaw_rate_deg_s: 0.0, z };
        let cmd = match self.phase {
            Phase::Takeoff { z_sp, since } => {
                let z_sp = (z_sp + cfg.takeoff_speed_m_s * dt).min(v.altitude);
                self.phase = if z_sp >= v.altitude
                    && (self.state.z - v.altitude).abs() < 0.05
                    && tick.age_state <= cfg.stale_after_s
                {
                    log(&format!("t={:.2} s: at {:.2} m, navigating", tick.t, self.state.z));
                    Phase::Navigate { since: now }
                } else {
                    Phase::Takeoff { z_sp, since }
                };
                Some(hover(z_sp))
            }
            Phase::Navigate { .. } | Phase::DryRun { .. } => return self.navigate(tick, log),
            Phase::Hover { until, z } => {
                if now >= until {
                    self.phase = Phase::Land { z_sp: z, settle_since: None };
                }
                Some(hover(z))
            }
            Phase::Land { z_sp, settle_since } => {
                let z_sp = (z_sp - cfg.land_speed_m_s * dt).max(cfg.land_final_z_m);
                // The altitude lags the ramp: hold the final setpoint until the estimate is
                // down (or LAND_SETTLE_S passes without it, e.g. with no telemetry), then stop
                // the motors, so they never stop with the vehicle in the air.
                let settle_since =
                    if z_sp <= cfg.land_final_z_m { Some(settle_since.unwrap_or(now)) } else { None };
                let down =
                    tick.age_state <= cfg.stale_after_s && self.state.z < cfg.land_final_z_m + LAND_DOWN_M;
                if settle_since.is_some_and(|s| down || now - s >= LAND_SETTLE_S) {
                    self.stopped_at = Some(now);
                    Some(VehicleCommand::Stop)
                } else {
                    self.phase = Phase::Land { z_sp, settle_since };
                    Some(hover(z_sp))
                }
            }
        };
        (cmd, 0.0, 0.0)
    }

    /// Asks the planner; a dry run prints the command instead of sending it. A non-finite
    /// command hovers, then lands.
    fn navigate(&mut self, tick: &Tick, log: &mut dyn FnMut(&str)) -> (Option<VehicleCommand>, f64, f64) {
        let (sc, v, t) = (self.sc, self.sc.vehicle, tick.t);
        let inp = PlannerInput {
            t,
            step: self.records.len(),
            pose: tick.pose,
            ranges: &tick.readings,
            beams: &sc.sensors.beams,
            max_range: sc.sensors.max_range,
            target: self.target.position(),
            speed: v.speed,
            r_min: v.r_min,
            r_max: v.r_max,
            dt: v.dt,
            oracle: None,
        };
        let c0 = std::time::Instant::now();
        let r_cmd = self.planner.plan(&inp);
        let plan_time_s = c0.elapsed().as_secs_f64();
        if !r_cmd.is_finite() {
            log(&format!("t={t:.2} s: planner returned {r_cmd}; hovering, then landing"));
            self.end = Some((EndReason::PlannerError, format!("command {r_cmd}")));
            self.phase = Phase::Hover { until: tick.now + self.cfg.hover_before_land_s, z: v.altitude };
            let c = VehicleCommand::Hover { vx: 0.0, vy: 0.0, yaw_rate_deg_s: 0.0, z: v.altitude };
            return (Some(c), r_cmd, plan_time_s);
        }
        let r = r_cmd.clamp(v.r_min, v.r_max);
        let c = VehicleCommand::Hover { vx: v.speed, vy: 0.0, yaw_rate_deg_s: r.to_degrees(), z: v.altitude };
        if matches!(self.phase, Phase::DryRun { .. }) {
            let pose = tick.pose;
            log(&format!(
                "t={t:.2} pose ({:.2}, {:.2}, {:.0} deg) ranges {:?} mm -> vx {:.2} m/s, yaw rate {:.1} deg/s, z {:.2} m (not sent)",
                pose.x, pose.y, pose.yaw.to_degrees(), self.ranges.mm, v.speed, r.to_degrees(), v.altitude
            ));
            (None, r_cmd, plan_time_s)
        } else {
            (Some(c), r_cmd, plan_time_s)
        }
    }

    /// The step record of this tick (world frame, known obstacles), kept and traced.
    fn record(
        &mut self,
        tick: &Tick,
        cmd: Option<VehicleCommand>,
        r_cmd: f64,
        plan_time_s: f64,
    ) -> Result<(), FlightError> {
        let (pose, dt) = (tick.pose, self.sc.vehicle.dt);
        let speed = self.prev_pose.map_or(0.0, |p: Pose2| (pose.position() - p.position()).norm() / dt);
        let r_est = self.prev_pose.map_or(0.0, |p: Pose2| wrap_angle(pose.yaw - p.yaw) / dt);
        self.prev_pose = Some(pose);
        let cl = self.world.clearance(pose.position());
        let dynamic = trinav_sim::episode::dynamic_snapshot(&self.world, &self.dyn_idx);
        let rec = StepRecord {
            step: self.records.len(),
            t: tick.t,
            x: pose.x,
            y: pose.y,
            z: self.state.z,
            yaw: pose.yaw,
            u: speed,
            r_cmd,
            r: r_est,
            ranges: tick.readings.to_vec(),
            dynamic,
            energy_j: 0.0,
            plan_time_s,
            clearance_centre: cl.map(|c| c.0),
            clearance_surface: cl.map(|c| c.1),
        };
        if let Some((w, p)) = self.trace.as_mut() {
            let extra = StepExtra {
                phase: self.phase.name(),
                host_t: tick.now,
                cmd: cmd.as_ref().map(cmd_json),
                age_state_s: Some(tick.age_state),
                age_ranges_s: Some(tick.age_ranges),
                ranges_mm: Some(self.ranges.mm),
                vbat: Some(self.state.vbat),
            };
            w.line("step", &rec, &extra).map_err(|source| FlightError::Trace { path: p.clone(), source })?;
        }
        self.records.push(rec);
        Ok(())
    }

    /// The summary, logged, and the trace's outcome line.
    pub(crate) fn finish(
        self,
        info: VehicleInfo,
        log: &mut dyn FnMut(&str),
    ) -> Result<FlightSummary, FlightError> {
        let (end_reason, detail) = self.end.unwrap_or((EndReason::UserStop, String::new()));
        let stats = self.link.stats();
        let summary =
            FlightSummary { end_reason, detail, landed: self.landed, records: self.records, stats, info };
        log(&format!(
            "ended: {} ({}); landed: {}",
            summary.end_reason,
            summary.detail,
            summary.landed.map_or("unknown (no telemetry)", |l| if l { "yes" } else { "NO" })
        ));
        if let Some((w, p)) = self.trace {
            write_outcome(w, &p, &summary, self.start)?;
        }
        Ok(summary)
    }
}

/// The trace's last line: the simulator's outcome (from the flight's end) plus why it
/// ended, whether it landed and the link counters.
fn write_outcome(
    mut w: FlightTraceWriter,
    p: &std::path::Path,
    summary: &FlightSummary,
    start: Pose2,
) -> Result<(), FlightError> {
    let terr = |source| FlightError::Trace { path: p.to_path_buf(), source };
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
    w.finish().map_err(terr)
}
