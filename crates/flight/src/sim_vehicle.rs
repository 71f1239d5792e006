//! The simulated Crazyflie behind `trinav sitl` and the in-process link: trinav-sim's
//! dynamics and range sensors in a scenario's world, driven by hover setpoints the way
//! the firmware's commander and supervisor drive a real vehicle.
//!
//! Firmware behaviour modelled (crazyflie-firmware `commander.c`, `supervisor.c`):
//! - a hover setpoint (`SETPOINT_HOVER`: body vx, vy, yaw rate deg/s CCW-positive, z) is
//!   held until the next one; the legacy hover type has a clockwise-positive yaw rate;
//! - 500 ms after the last setpoint the vehicle levels out: we hold zero body velocity and
//!   zero yaw rate at the last altitude (the firmware levels the attitude, which brakes the
//!   vehicle by drag; holding zero velocity is the closest setpoint our PID model takes);
//! - 2 s after the last setpoint, or on a stop setpoint, the motors stop: below 0.1 m the
//!   vehicle is landed, above it falls (recorded as a fall);
//! - touching an obstacle is a crash: the motors stop and the vehicle stays down (the
//!   firmware's supervisor locks a tumbled vehicle until it is rebooted).
//!
//! The state estimate is reported in the frame the Flow deck booted in: origin and yaw 0
//! where the vehicle stood at power-on (the scenario's start pose, unless
//! [`SitlConfig::moved_after_boot`] says otherwise). Ranges come from the Multi-ranger at
//! 10 Hz, in mm, 32767 for no return.

use crate::crtp::RANGE_NO_RETURN_MM;
use crate::sitl_config::SitlConfig;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use trinav_core::{wrap_angle, ConfigError, Pose2, RangeReading, Vec2};
use trinav_sim::{make_dynamics, Dynamics, RangeSensor, Scenario, Setpoint, World};

/// Physics tick of the simulated vehicle (s).
pub const TICK_S: f64 = 0.01;
/// Period of the Multi-ranger's readings (s).
pub const RANGER_PERIOD_S: f64 = 0.1;
/// The supervisor levels out this long after the last setpoint (s).
pub const LEVEL_OUT_AFTER_S: f64 = 0.5;
/// The supervisor stops the motors this long after the last setpoint (s).
pub const MOTORS_OFF_AFTER_S: f64 = 2.0;
/// Below this altitude stopping the motors is a landing, above it a fall (m).
pub const LANDED_BELOW_M: f64 = 0.1;

/// A command as the vehicle receives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VehicleCommand {
    /// Hover setpoint: body vx, vy (m/s), yaw rate (deg/s, CCW-positive), z (m).
    Hover {
        /// Body forward speed (m/s).
        vx: f64,
        /// Body lateral speed (m/s, + left).
        vy: f64,
        /// Yaw rate (deg/s, CCW-positive).
        yaw_rate_deg_s: f64,
        /// Altitude (m).
        z: f64,
    },
    /// Stop the motors.
    Stop,
}

/// The state estimate as logged (`stateEstimate.x/y/z` in m, `.yaw` in deg) and `pm.vbat`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateEstimate {
    /// Vehicle time (ms since boot).
    pub timestamp_ms: u32,
    /// Estimate x (m, boot frame).
    pub x: f64,
    /// Estimate y (m, boot frame).
    pub y: f64,
    /// Estimate z (m).
    pub z: f64,
    /// Estimate yaw (deg, boot frame, CCW).
    pub yaw_deg: f64,
    /// Battery voltage (V).
    pub vbat: f64,
}

/// Multi-ranger readings as logged (`range.front/left/right`, mm, 32767 = no return).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RangeSample {
    /// Vehicle time (ms since boot).
    pub timestamp_ms: u32,
    /// front, left, right (mm).
    pub mm: [u16; 3],
}

/// What happened to the simulated vehicle, for tests and the server's report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VehicleReport {
    /// Whether the motors are running.
    pub flying: bool,
    /// Takeoffs so far.
    pub takeoffs: usize,
    /// Landings (motors stopped below [`LANDED_BELOW_M`]).
    pub landings: usize,
    /// Falls (motors stopped above it), with the altitude (m).
    pub falls: Vec<f64>,
    /// Obstacle contacts (scenario index of the obstacle); contact stops the motors.
    pub contacts: Vec<usize>,
    /// Times the supervisor levelled the vehicle out for lack of setpoints.
    pub level_outs: usize,
    /// Times the supervisor stopped the motors for lack of setpoints.
    pub supervisor_stops: usize,
    /// Smallest distance from the vehicle centre to an obstacle surface while flying (m).
    pub min_clearance_m: Option<f64>,
    /// Highest altitude (m).
    pub max_z: f64,
}

/// The simulated vehicle.
pub struct SimVehicle {
    scenario: Scenario,
    cfg: SitlConfig,
    world: World,
    dynamics: Box<dyn Dynamics>,
    sensor: RangeSensor,
    rng: ChaCha8Rng,
    /// Time since boot (s).
    t: f64,
    takeoff_t: Option<f64>,
    flying: bool,
    crashed: bool,
    levelled: bool,
    ground: Pose2,
    last_sp: Option<(Setpoint, f64)>,
    ranges: Vec<RangeReading>,
    sources: Vec<Option<usize>>,
    next_sense_t: f64,
    boot: Pose2,
    report: VehicleReport,
}

impl SimVehicle {
    /// A vehicle standing at the scenario's start, motors off, at t = 0.
    pub fn new(scenario: &Scenario, cfg: &SitlConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        scenario.validate().map_err(|e| ConfigError::new(e.field().unwrap_or("scenario"), e.to_string()))?;
        let dynamics =
            make_dynamics(cfg.dynamics, scenario).map_err(|e| ConfigError::new("dynamics", e.to_string()))?;
        let start = scenario.start.pose();
        // The estimator booted where the vehicle was before it was moved.
        let [mx, my, myaw] = cfg.moved_after_boot;
        let boot_yaw = wrap_angle(start.yaw - myaw);
        let boot_pos = start.position() - Pose2::new(0.0, 0.0, boot_yaw).body_to_world(Vec2::new(mx, my));
        let mut v = Self {
            scenario: scenario.clone(),
            cfg: cfg.clone(),
            world: World::new(scenario.workspace, &scenario.obstacles),
            dynamics,
            sensor: RangeSensor::new(scenario.sensors.clone(), cfg.sensor_noise),
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            t: 0.0,
            takeoff_t: None,
            flying: false,
            crashed: false,
            levelled: false,
            ground: start,
            last_sp: None,
            ranges: Vec::new(),
            sources: Vec::new(),
            next_sense_t: 0.0,
            boot: Pose2::new(boot_pos.x, boot_pos.y, boot_yaw),
            report: VehicleReport::default(),
        };
        v.sense();
        Ok(v)
    }

    /// The scenario it flies in.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Its settings.
    pub fn config(&self) -> &SitlConfig {
        &self.cfg
    }

    /// Time since boot (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Time since takeoff (s), if it has taken off.
    pub fn time_since_takeoff(&self) -> Option<f64> {
        self.takeoff_t.map(|t0| self.t - t0)
    }

    /// What has happened so far.
    pub fn report(&self) -> &VehicleReport {
        &self.report
    }

    /// True pose and altitude in the scenario's world frame.
    pub fn true_pose(&self) -> (Pose2, f64) {
        if self.flying {
            let s = self.dynamics.state();
            (s.pose(), s.z)
        } else {
            (self.ground, 0.0)
        }
    }

    /// Whether the link is down at the current time (a scheduled fault).
    pub fn link_down(&self) -> bool {
        match (self.cfg.faults.link_drop_at_s, self.time_since_takeoff()) {
            (Some(at), Some(ts)) => ts >= at && ts < at + self.cfg.faults.link_drop_duration(),
            _ => false,
        }
    }

    /// Whether the range log block still sends (a scheduled fault stops it).
    pub fn ranges_logging(&self) -> bool {
        match (self.cfg.faults.ranges_stale_at_s, self.time_since_takeoff()) {
            (Some(at), Some(ts)) => ts < at,
            _ => true,
        }
    }

    /// Applies a command received now.
    pub fn command(&mut self, cmd: VehicleCommand) {
        match cmd {
            VehicleCommand::Stop => {
                if self.flying {
                    self.motors_off();
                }
                self.last_sp = None;
            }
            VehicleCommand::Hover { vx, vy, yaw_rate_deg_s, z } => {
                if ![vx, vy, yaw_rate_deg_s, z].iter().all(|v| v.is_finite()) {
                    return; // the firmware ignores malformed setpoints too
                }
                let sp = Setpoint { u: vx, v: vy, z, r: yaw_rate_deg_s.to_radians() };
                if !self.flying {
                    if z <= 0.0 || self.crashed {
                        return;
                    }
                    self.dynamics.reset(self.ground, 0.0, 0.0);
                    self.flying = true;
                    self.report.takeoffs += 1;
                    self.takeoff_t.get_or_insert(self.t);
                }
                self.levelled = false;
                self.last_sp = Some((sp, self.t));
            }
        }
    }

    fn motors_off(&mut self) {
        let (pose, z) = self.true_pose();
        self.flying = false;
        self.ground = pose;
        if z < LANDED_BELOW_M {
            self.report.landings += 1;
        } else {
            self.report.falls.push(z);
        }
    }

    /// Advances the simulation to time `t` (s since boot) in [`TICK_S`] steps.
    pub fn advance_to(&mut self, t: f64) {
        while self.t + TICK_S <= t + 1e-9 {
            self.tick();
        }
    }

    fn tick(&mut self) {
        if self.flying {
            let (sp0, at) = self.last_sp.unwrap_or((Setpoint { u: 0.0, v: 0.0, z: 0.0, r: 0.0 }, self.t));
            let age = self.t - at;
            let sp = if age >= MOTORS_OFF_AFTER_S {
                None
            } else if age >= LEVEL_OUT_AFTER_S {
                if !self.levelled {
                    self.levelled = true;
                    self.report.level_outs += 1;
                }
                Some(Setpoint { u: 0.0, v: 0.0, z: sp0.z, r: 0.0 })
            } else {
                Some(sp0)
            };
            match sp {
                None => {
                    self.report.supervisor_stops += 1;
                    self.motors_off();
                    self.last_sp = None;
                }
                Some(sp) => {
                    self.dynamics.step(&sp, TICK_S, self.scenario.wind.vector());
                }
            }
        }
        self.t += TICK_S;
        if let Some(t0) = self.takeoff_t {
            self.world.set_time(self.t - t0);
        }
        if self.flying {
            let s = self.dynamics.state();
            self.report.max_z = self.report.max_z.max(s.z);
            let p = s.pose().position();
            if let Some((_, surf)) = self.world.clearance(p) {
                let m = self.report.min_clearance_m.map_or(surf, |c: f64| c.min(surf));
                self.report.min_clearance_m = Some(m);
            }
            if let Some(i) = self.world.disc_contact(p, self.scenario.vehicle.body_radius) {
                self.report.contacts.push(i);
                self.crashed = true;
                self.motors_off();
                self.last_sp = None;
            } else if s.z <= 0.0 && self.last_sp.is_some_and(|(sp, _)| sp.z < LANDED_BELOW_M) {
                self.motors_off();
                self.last_sp = None;
            }
        }
        if self.t + 1e-9 >= self.next_sense_t {
            self.sense();
        }
    }

    fn sense(&mut self) {
        let (pose, _) = self.true_pose();
        self.sensor.read(&self.world, &pose, &mut self.rng, &mut self.ranges, &mut self.sources);
        self.next_sense_t += RANGER_PERIOD_S;
    }

    fn timestamp_ms(&self) -> u32 {
        (self.t * 1000.0).round() as u32
    }

    /// The state estimate now (boot frame).
    pub fn state_estimate(&self) -> StateEstimate {
        let (pose, z) = self.true_pose();
        let p = self.boot.world_to_body(pose.position());
        let vbat = self.cfg.battery_v - if self.flying { self.cfg.battery_sag_v } else { 0.0 };
        StateEstimate {
            timestamp_ms: self.timestamp_ms(),
            x: p.x,
            y: p.y,
            z,
            yaw_deg: wrap_angle(pose.yaw - self.boot.yaw).to_degrees(),
            vbat,
        }
    }

    /// The latest Multi-ranger readings (mm), faults applied.
    pub fn range_sample(&self) -> RangeSample {
        let mut mm = [RANGE_NO_RETURN_MM; 3];
        for (i, slot) in mm.iter_mut().enumerate() {
            if let Some(Some(d)) = self.ranges.get(i) {
                *slot = ((d * 1000.0).round() as u32).min(RANGE_NO_RETURN_MM as u32 - 1) as u16;
            }
        }
        if let (Some(b), Some(ts)) = (self.cfg.faults.stuck_beam, self.time_since_takeoff()) {
            if ts >= self.cfg.faults.stuck_beam_at_s {
                mm[b] = RANGE_NO_RETURN_MM;
            }
        }
        if !self.cfg.multiranger {
            mm = [0; 3];
        }
        RangeSample { timestamp_ms: self.timestamp_ms(), mm }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trinav_sim::{StartPose, Target, Workspace};

    fn open_world() -> Scenario {
        Scenario::empty(
            "open",
            Workspace::centred_square(10.0),
            StartPose { x: 1.0, y: -1.0, yaw: 0.5 },
            Target { x: 3.0, y: 0.0, radius: 0.1 },
        )
    }

    fn hover(vx: f64, r: f64, z: f64) -> VehicleCommand {
        VehicleCommand::Hover { vx, vy: 0.0, yaw_rate_deg_s: r, z }
    }

    #[test]
    fn estimate_is_in_the_boot_frame_and_follows_the_setpoints() {
        let sc = open_world();
        let mut v = SimVehicle::new(&sc, &SitlConfig { sensor_noise: false, ..Default::default() }).unwrap();
        let e = v.state_estimate();
        assert!(e.x.abs() < 1e-12 && e.y.abs() < 1e-12 && e.yaw_deg.abs() < 1e-12 && e.z == 0.0);
        for k in 1..=40 {
            v.command(hover(0.0, 0.0, 0.3));
            v.advance_to(k as f64 * 0.1);
        }
        assert!((v.state_estimate().z - 0.3).abs() < 0.05, "z {}", v.state_estimate().z);
        for k in 41..=80 {
            v.command(hover(0.5, 20.0, 0.3));
            v.advance_to(k as f64 * 0.1);
        }
        let e = v.state_estimate();
        // Forward in the boot frame and turned CCW by about 20 deg/s for 4 s.
        assert!(e.x > 1.2, "x {}", e.x);
        assert!(e.yaw_deg > 60.0 && e.yaw_deg < 90.0, "yaw {}", e.yaw_deg);
        assert!(v.report().flying || v.report().takeoffs == 1);
    }

    #[test]
    fn supervisor_levels_out_then_stops_the_motors() {
        let sc = open_world();
        let mut v = SimVehicle::new(&sc, &SitlConfig::default()).unwrap();
        for k in 1..=30 {
            v.command(hover(0.0, 0.0, 0.5));
            v.advance_to(k as f64 * 0.1);
        }
        v.advance_to(3.0 + 0.6);
        assert_eq!(v.report().level_outs, 1);
        assert!(v.flying);
        v.advance_to(3.0 + 2.1);
        assert!(!v.flying);
        assert_eq!(v.report().supervisor_stops, 1);
        assert_eq!(v.report().falls.len(), 1, "stopped at 0.5 m: a fall");
    }

    #[test]
    fn moved_after_boot_offsets_the_estimate() {
        let sc = open_world();
        let cfg = SitlConfig { moved_after_boot: [0.5, 0.0, 0.0], ..Default::default() };
        let v = SimVehicle::new(&sc, &cfg).unwrap();
        let e = v.state_estimate();
        assert!((e.x - 0.5).abs() < 1e-9 && e.y.abs() < 1e-9, "{e:?}");
    }
}
