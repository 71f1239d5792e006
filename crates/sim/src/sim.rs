//! One episode's simulator: dynamics + world + sensors, advanced one control step at a time.
//!
//! Step order inside [`Sim::step`]: clip r; hold the setpoint for dt (dynamics
//! integrate); obstacles advance to t + dt; check collision (the vehicle disc of
//! `body_radius` against every shape), exit (the workspace), success (capture radius),
//! timeout (max steps), in that priority; then cast the beams at the new time to produce
//! [`Sim::ranges`] for the next planner call.

use crate::{
    dynamics::{Dynamics, DynamicsKind, Setpoint, VehicleState},
    kinematic::Kinematic,
    scenario::{Scenario, Target},
    sensor::RangeSensor,
    world::World,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use trinav_core::{Beam, ConfigError, PlannerInput, Pose2, RangeReading, Shape, Vec2, WorldOracle};

/// Run options that are not part of the world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimOptions {
    /// Dynamics model (default kinematic).
    pub dynamics: DynamicsKind,
    /// Apply the scenario's sensor noise (range noise, dropouts, pose noise); default true.
    pub sensor_noise: bool,
    /// Noise seed (default 0).
    pub seed: u64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self { dynamics: DynamicsKind::Kinematic, sensor_noise: true, seed: 0 }
    }
}

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Termination {
    /// The vehicle centre came within the target's capture radius.
    Success,
    /// The vehicle disc touched an obstacle.
    Collision,
    /// The vehicle centre left the workspace.
    Exit,
    /// The step limit was reached (truncation; a failure for the success rate).
    Timeout,
}

impl Termination {
    /// Lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            Termination::Success => "success",
            Termination::Collision => "collision",
            Termination::Exit => "exit",
            Termination::Timeout => "timeout",
        }
    }
}

impl Termination {
    /// Every way an episode ends.
    pub const ALL: [Termination; 4] =
        [Termination::Success, Termination::Collision, Termination::Exit, Termination::Timeout];
}

impl std::str::FromStr for Termination {
    type Err = String;
    /// The inverse of [`Termination::as_str`].
    fn from_str(s: &str) -> Result<Self, String> {
        Termination::ALL.into_iter().find(|t| t.as_str() == s).ok_or_else(|| {
            format!(
                "unknown termination `{s}` (allowed: {})",
                Termination::ALL.map(|t| t.as_str()).join(", ")
            )
        })
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Errors of the simulator.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario or options are invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// `target_index` is out of range.
    #[error("target index {index} is out of range: the scenario has {count} targets")]
    TargetIndex {
        /// Requested index.
        index: usize,
        /// Number of targets.
        count: usize,
    },
    /// The requested dynamics model cannot be built.
    #[error("dynamics `{0}` is not available: {1}")]
    Dynamics(DynamicsKind, String),
    /// The planner returned a non-finite yaw rate.
    #[error("non-finite yaw-rate command {0} at step {1}")]
    NonFiniteCommand(f64, usize),
    /// `step` was called after the episode ended.
    #[error("the episode already ended ({0})")]
    Terminated(Termination),
}

/// What one control step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Command as given (rad/s).
    pub r_cmd: f64,
    /// Command after clipping to [r_min, r_max] (rad/s).
    pub r_applied: f64,
    /// Electrical energy drawn during this step (J).
    pub energy_j: f64,
    /// Set when the episode ended at this step.
    pub termination: Option<Termination>,
}

/// The simulator of one scenario and target.
pub struct Sim {
    scenario: Scenario,
    target_index: usize,
    target: Target,
    opts: SimOptions,
    /// The world and which obstacle each current reading came from: one value, so that a
    /// planner's oracle can tell both.
    sensed: Sensed,
    dynamics: Box<dyn Dynamics>,
    sensor: RangeSensor,
    rng: ChaCha8Rng,
    step: usize,
    energy: f64,
    termination: Option<Termination>,
    ranges: Vec<RangeReading>,
    est_pose: Pose2,
    /// Commands issued but not all applied yet (with `vehicle.command_latency_s`), oldest
    /// first.
    issued: std::collections::VecDeque<f64>,
}

/// The world and the obstacle each of the current readings returned from (scenario
/// order, in beam order; `None` for no return).
struct Sensed {
    world: World,
    sources: Vec<Option<usize>>,
}

impl WorldOracle for Sensed {
    fn shapes_at(&self, t: f64, out: &mut Vec<Shape>) {
        self.world.shapes_at(t, out);
    }

    fn range_sources(&self) -> Option<&[Option<usize>]> {
        Some(&self.sources)
    }
}

/// Builds the dynamics model of `kind` for a scenario.
pub fn make_dynamics(kind: DynamicsKind, scenario: &Scenario) -> Result<Box<dyn Dynamics>, SimError> {
    match kind {
        DynamicsKind::Kinematic => Ok(Box::new(Kinematic::new(scenario.vehicle.kinematic)?)),
        DynamicsKind::Quadrotor => make_quadrotor(scenario),
    }
}

fn make_quadrotor(scenario: &Scenario) -> Result<Box<dyn Dynamics>, SimError> {
    let q = crate::quadrotor::Quadrotor::new(scenario.vehicle.quadrotor)
        .map_err(|e| SimError::Dynamics(DynamicsKind::Quadrotor, e.to_string()))?;
    Ok(Box::new(q))
}

impl Sim {
    /// Validates the scenario, builds the world and the dynamics, and resets to the start
    /// with noise seed `opts.seed`.
    pub fn new(scenario: &Scenario, target_index: usize, opts: &SimOptions) -> Result<Sim, SimError> {
        let dynamics = make_dynamics(opts.dynamics, scenario)?;
        Sim::with_dynamics(scenario, target_index, opts, dynamics)
    }

    /// Like [`Sim::new`] with a caller-supplied dynamics model (`opts.dynamics` is then
    /// only a label).
    pub fn with_dynamics(
        scenario: &Scenario,
        target_index: usize,
        opts: &SimOptions,
        dynamics: Box<dyn Dynamics>,
    ) -> Result<Sim, SimError> {
        scenario.validate().map_err(|e| match e {
            crate::scenario::ScenarioError::Invalid(c) => SimError::Config(c),
            other => SimError::Config(ConfigError::new(other.field().unwrap_or(""), other.to_string())),
        })?;
        let target = *scenario
            .targets
            .get(target_index)
            .ok_or(SimError::TargetIndex { index: target_index, count: scenario.targets.len() })?;
        let mut sim = Sim {
            scenario: scenario.clone(),
            target_index,
            target,
            opts: *opts,
            sensed: Sensed {
                world: World::new(scenario.workspace, &scenario.obstacles),
                sources: Vec::with_capacity(scenario.sensors.beams.len()),
            },
            dynamics,
            sensor: RangeSensor::new(scenario.sensors.clone(), opts.sensor_noise),
            rng: ChaCha8Rng::seed_from_u64(opts.seed),
            step: 0,
            energy: 0.0,
            termination: None,
            ranges: Vec::with_capacity(scenario.sensors.beams.len()),
            est_pose: scenario.start.pose(),
            issued: std::collections::VecDeque::new(),
        };
        sim.reset(opts.seed);
        Ok(sim)
    }

    /// Back to the start at t = 0 with a fresh noise stream from `seed`.
    pub fn reset(&mut self, seed: u64) {
        self.opts.seed = seed;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        let v = &self.scenario.vehicle;
        self.dynamics.reset(self.scenario.start.pose(), v.altitude, v.speed);
        self.step = 0;
        self.energy = 0.0;
        self.termination = None;
        self.issued.clear();
        self.sensed.world.set_time(0.0);
        self.sense();
    }

    /// Flies to another of the scenario's targets from now on (call [`Sim::reset`] after
    /// it to restart the episode).
    pub fn set_target(&mut self, target_index: usize) -> Result<(), SimError> {
        self.target = *self
            .scenario
            .targets
            .get(target_index)
            .ok_or(SimError::TargetIndex { index: target_index, count: self.scenario.targets.len() })?;
        self.target_index = target_index;
        Ok(())
    }

    /// Switches the world's grid broad phase (default on); results are identical.
    pub fn set_broadphase(&mut self, on: bool) {
        self.sensed.world.set_broadphase(on);
    }

    fn sense(&mut self) {
        let pose = self.dynamics.state().pose();
        let Sensed { world, sources } = &mut self.sensed;
        self.sensor.read(world, &pose, &mut self.rng, &mut self.ranges, sources);
        self.est_pose = self.sensor.estimate_pose(&pose, &mut self.rng);
    }

    /// Holds command `r` (issued now) for one control period and returns the energy. With
    /// a command latency L = k dt + f, the vehicle flies, during this period, the command
    /// issued k + 1 periods ago for f seconds and then the one issued k periods ago; before
    /// the first command arrives it flies straight (r = 0).
    fn actuate(&mut self, r: f64) -> f64 {
        // The scalars only: the vehicle config holds the whole quadrotor parameter set.
        let v = &self.scenario.vehicle;
        let (speed, altitude, dt, lat) = (v.speed, v.altitude, v.dt, v.command_latency_s);
        let wind = self.scenario.wind.vector();
        let sp = |r: f64| Setpoint { u: speed, v: 0.0, z: altitude, r };
        if lat <= 0.0 {
            return self.dynamics.step(&sp(r), dt, wind);
        }
        // Whole periods and the remainder, robust to lat being a float multiple of dt.
        let k = (lat / dt + 1e-9).floor() as usize;
        let f = lat - k as f64 * dt;
        self.issued.push_back(r);
        let n = self.issued.len();
        let ago = |j: usize| if n > j { self.issued[n - 1 - j] } else { 0.0 };
        let (older, newer) = (ago(k + 1), ago(k));
        let e = if f > 1e-9 {
            self.dynamics.step(&sp(older), f, wind) + self.dynamics.step(&sp(newer), dt - f, wind)
        } else {
            self.dynamics.step(&sp(newer), dt, wind)
        };
        while self.issued.len() > k + 2 {
            self.issued.pop_front();
        }
        e
    }

    /// Episode time (s): step index times dt.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.scenario.vehicle.dt
    }

    /// Control steps taken so far.
    pub fn step_index(&self) -> usize {
        self.step
    }

    /// True vehicle state.
    pub fn state(&self) -> VehicleState {
        self.dynamics.state()
    }

    /// True planar pose.
    pub fn pose(&self) -> Pose2 {
        self.dynamics.state().pose()
    }

    /// The pose the planner is given (with pose noise when enabled).
    pub fn estimated_pose(&self) -> Pose2 {
        self.est_pose
    }

    /// Readings at the current time, in beam order.
    pub fn ranges(&self) -> &[RangeReading] {
        &self.ranges
    }

    /// For each reading of [`Sim::ranges`], the index (scenario order) of the obstacle it
    /// came from; `None` where the reading is no return.
    pub fn range_sources(&self) -> &[Option<usize>] {
        &self.sensed.sources
    }

    /// Beam geometry (body frame).
    pub fn beams(&self) -> &[Beam] {
        &self.scenario.sensors.beams
    }

    /// Sensor max range (m).
    pub fn max_range(&self) -> f64 {
        self.scenario.sensors.max_range
    }

    /// Target position.
    pub fn target(&self) -> Vec2 {
        self.target.position()
    }

    /// Target capture radius (m).
    pub fn target_radius(&self) -> f64 {
        self.target.radius
    }

    /// Index of the target in the scenario.
    pub fn target_index(&self) -> usize {
        self.target_index
    }

    /// The world at the current time.
    pub fn world(&self) -> &World {
        &self.sensed.world
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The options (seed = the latest reset's).
    pub fn options(&self) -> &SimOptions {
        &self.opts
    }

    /// Name of the dynamics model.
    pub fn dynamics_name(&self) -> &'static str {
        self.dynamics.name()
    }

    /// What the planner sees now (`oracle` = the true world).
    pub fn planner_input(&self) -> PlannerInput<'_> {
        let v = &self.scenario.vehicle;
        PlannerInput {
            t: self.time(),
            step: self.step,
            pose: self.est_pose,
            ranges: &self.ranges,
            beams: &self.scenario.sensors.beams,
            max_range: self.scenario.sensors.max_range,
            target: self.target.position(),
            speed: v.speed,
            r_min: v.r_min,
            r_max: v.r_max,
            dt: v.dt,
            oracle: Some(&self.sensed),
        }
    }

    /// Advances one control step with yaw-rate command `r_cmd` (clipped to [r_min, r_max]).
    pub fn step(&mut self, r_cmd: f64) -> Result<StepReport, SimError> {
        if let Some(t) = self.termination {
            return Err(SimError::Terminated(t));
        }
        if !r_cmd.is_finite() {
            return Err(SimError::NonFiniteCommand(r_cmd, self.step));
        }
        let v = self.scenario.vehicle;
        let r = r_cmd.clamp(v.r_min, v.r_max);
        let e = self.actuate(r);
        self.energy += e;
        self.step += 1;
        self.sensed.world.set_time(self.time());
        let p = self.dynamics.state().pose().position();
        self.termination = if self.sensed.world.disc_contact(p, v.body_radius).is_some() {
            Some(Termination::Collision)
        } else if !self.scenario.workspace.contains(p) {
            Some(Termination::Exit)
        } else if (p - self.target.position()).norm() <= self.target.radius {
            Some(Termination::Success)
        } else if self.step >= self.scenario.episode.max_steps {
            Some(Termination::Timeout)
        } else {
            None
        };
        self.sense();
        Ok(StepReport { r_cmd, r_applied: r, energy_j: e, termination: self.termination })
    }

    /// Why the episode ended, once it has.
    pub fn termination(&self) -> Option<Termination> {
        self.termination
    }

    /// Cumulative electrical energy (J).
    pub fn energy_j(&self) -> f64 {
        self.energy
    }
}
