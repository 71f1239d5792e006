//! Running a planner through one episode, with per-step records.

use crate::sim::{Sim, SimError, Termination};
use crate::world::World;
use crate::VehicleState;
use serde::{Deserialize, Serialize};
use trinav_core::{Planner, Shape, Vec2};

/// A moving obstacle's position at one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DynamicObs {
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// Radius (m).
    pub radius: f64,
}

/// One control step as the planner saw and answered it: the state, readings and world at
/// time `t` (before the command), the command, and the energy drawn up to `t`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Control step index (0-based).
    pub step: usize,
    /// Time (s).
    pub t: f64,
    /// True world x (m).
    pub x: f64,
    /// True world y (m).
    pub y: f64,
    /// Altitude (m).
    pub z: f64,
    /// True yaw (rad).
    pub yaw: f64,
    /// Forward body speed (m/s).
    pub u: f64,
    /// Yaw-rate command the planner returned at this step (rad/s, before clipping).
    pub r_cmd: f64,
    /// Actual yaw rate at `t` (rad/s).
    pub r: f64,
    /// Readings at `t` in beam order (m, `None` = no return).
    pub ranges: Vec<Option<f64>>,
    /// Moving obstacles at `t`, in scenario order.
    pub dynamic: Vec<DynamicObs>,
    /// Cumulative energy up to `t` (J).
    pub energy_j: f64,
    /// Wall time of the planner call (s); 0 when timing is off.
    pub plan_time_s: f64,
    /// Distance from the vehicle centre to the nearest obstacle centre (circle centre or
    /// wall centre line) at `t` (m); `None` without obstacles. The paper's convention.
    pub clearance_centre: Option<f64>,
    /// Distance from the vehicle centre to the nearest obstacle surface at `t` (m).
    pub clearance_surface: Option<f64>,
}

/// Outcome of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Why it ended.
    pub termination: Termination,
    /// Control steps taken.
    pub steps: usize,
    /// Total electrical energy (J).
    pub energy_j: f64,
    /// State after the last step.
    pub final_state: FinalState,
    /// One record per control step (empty when recording is off).
    pub records: Vec<StepRecord>,
    /// What was hit, when the episode ended in a collision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<Contact>,
}

/// What kind of obstacle a collision was with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleKind {
    /// A static cylinder.
    Static,
    /// A moving cylinder (linear or pendulum motion).
    Moving,
    /// A wall.
    Wall,
}

impl ObstacleKind {
    /// `static`, `moving` or `wall`.
    pub fn as_str(&self) -> &'static str {
        match self {
            ObstacleKind::Static => "static",
            ObstacleKind::Moving => "moving",
            ObstacleKind::Wall => "wall",
        }
    }
}

impl std::str::FromStr for ObstacleKind {
    type Err = String;
    /// The inverse of [`ObstacleKind::as_str`].
    fn from_str(s: &str) -> Result<Self, String> {
        [ObstacleKind::Static, ObstacleKind::Moving, ObstacleKind::Wall]
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| format!("unknown collider kind `{s}` (allowed: static, moving, wall)"))
    }
}

/// The obstacle a collision was with, and how long before contact a beam first returned
/// from it: with no or too little warning no planner on these readings could have avoided
/// it (only pose, target and ranges reach the sparse planners).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Index in the scenario's obstacle list.
    pub obstacle: usize,
    /// Its kind.
    pub kind: ObstacleKind,
    /// Direction of the obstacle's nearest surface point in the body frame at contact
    /// (rad, CCW from forward, in (-pi, pi]).
    pub bearing: f64,
    /// Warning time: control steps between the first step at which a beam returned from
    /// this obstacle (the reading came from its surface; noise and dropouts included) and
    /// the contact; `None` if no beam ever did. For a wall, only returns within
    /// [`WALL_WARNING_RADIUS_M`] of the point of contact count: a wall seen at one end
    /// gives no warning of a collision at the other.
    pub warning_steps: Option<usize>,
}

/// How near the point of contact on a wall's centre line a return must have been to count
/// as warning of that collision (m): the vehicle's 0.07 m body radius plus the largest
/// stretch of wall a beam sweeping past at the 0.05 m a step leaves between returns, with
/// room for the reading's noise.
pub const WALL_WARNING_RADIUS_M: f64 = 0.3;

/// The vehicle state when the episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalState {
    /// Time (s).
    pub t: f64,
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// Altitude (m).
    pub z: f64,
    /// Yaw (rad).
    pub yaw: f64,
}

impl FinalState {
    fn of(t: f64, s: &VehicleState) -> Self {
        Self { t, x: s.x, y: s.y, z: s.z, yaw: s.yaw }
    }
}

impl EpisodeSummary {
    /// Whether the target was reached.
    pub fn success(&self) -> bool {
        self.termination == Termination::Success
    }

    /// Positions visited: every record's, then the final one (needs records).
    pub fn positions(&self) -> Vec<(f64, f64)> {
        let mut p: Vec<(f64, f64)> = self.records.iter().map(|r| (r.x, r.y)).collect();
        p.push((self.final_state.x, self.final_state.y));
        p
    }

    /// Path length (m): sum of distances between consecutive positions (needs records).
    pub fn path_length(&self) -> f64 {
        self.positions().windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum()
    }

    /// Mean planning time per step (s), if any steps were recorded.
    pub fn mean_plan_time_s(&self) -> Option<f64> {
        (!self.records.is_empty())
            .then(|| self.records.iter().map(|r| r.plan_time_s).sum::<f64>() / self.records.len() as f64)
    }
}

/// How [`run_episode_with`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeOptions {
    /// Keep one [`StepRecord`] per step (default true).
    pub record: bool,
    /// Measure the planner's wall time (default true). Off gives bit-identical records.
    pub time_planner: bool,
}

impl Default for EpisodeOptions {
    fn default() -> Self {
        Self { record: true, time_planner: true }
    }
}

/// Where the obstacles at `indices` (the moving ones) are now, for a step record: a
/// cylinder's centre and radius, a wall's midpoint and half thickness.
pub fn dynamic_snapshot(world: &World, indices: &[usize]) -> Vec<DynamicObs> {
    indices
        .iter()
        .map(|&i| match world.shape(i) {
            Shape::Circle(c) => DynamicObs { x: c.c.x, y: c.c.y, radius: c.r },
            Shape::Segment(sg) => DynamicObs {
                x: 0.5 * (sg.a.x + sg.b.x),
                y: 0.5 * (sg.a.y + sg.b.y),
                radius: sg.half_thickness,
            },
        })
        .collect()
}

/// Runs `planner` from the sim's current state until the episode ends (the caller resets
/// both beforehand; this calls `planner.reset()` only if the sim is at step 0). Records
/// every step and times the planner.
pub fn run_episode(sim: &mut Sim, planner: &mut dyn Planner) -> Result<EpisodeSummary, SimError> {
    run_episode_with(sim, planner, &EpisodeOptions::default())
}

/// [`run_episode`] with options.
pub fn run_episode_with(
    sim: &mut Sim,
    planner: &mut dyn Planner,
    opts: &EpisodeOptions,
) -> Result<EpisodeSummary, SimError> {
    if sim.step_index() == 0 {
        planner.reset();
    }
    let mut records = Vec::new();
    let dyn_idx: Vec<usize> =
        sim.world().obstacles().iter().enumerate().filter(|(_, o)| o.is_dynamic()).map(|(i, _)| i).collect();
    let mut seen = Seen { first: vec![None; sim.world().obstacles().len()], wall_returns: Vec::new() };
    while sim.termination().is_none() {
        seen.mark(sim);
        let t0 = opts.time_planner.then(std::time::Instant::now);
        let r_cmd = planner.plan(&sim.planner_input());
        let plan_time_s = t0.map_or(0.0, |t| t.elapsed().as_secs_f64());
        if opts.record {
            let s = sim.state();
            let w = sim.world();
            let dynamic = dynamic_snapshot(w, &dyn_idx);
            let cl = w.clearance(s.pose().position());
            records.push(StepRecord {
                step: sim.step_index(),
                t: sim.time(),
                x: s.x,
                y: s.y,
                z: s.z,
                yaw: s.yaw,
                u: s.u,
                r_cmd,
                r: s.r,
                ranges: sim.ranges().to_vec(),
                dynamic,
                energy_j: sim.energy_j(),
                plan_time_s,
                clearance_centre: cl.map(|c| c.0),
                clearance_surface: cl.map(|c| c.1),
            });
        }
        sim.step(r_cmd)?;
    }
    let s = sim.state();
    let contact = (sim.termination() == Some(Termination::Collision)).then(|| contact(sim, &seen)).flatten();
    Ok(EpisodeSummary {
        // The loop ends only once a termination is set.
        termination: sim.termination().unwrap_or(Termination::Timeout),
        steps: sim.step_index(),
        energy_j: sim.energy_j(),
        final_state: FinalState::of(sim.time(), &s),
        records,
        contact,
    })
}

/// What the beams have returned so far, for the warning time of a collision.
struct Seen {
    /// Per obstacle, the first step at which a beam returned from it.
    first: Vec<Option<usize>>,
    /// Every return from a wall: (obstacle, step, world point of the return).
    wall_returns: Vec<(usize, usize, Vec2)>,
}

impl Seen {
    /// Notes, for every beam that returned at this step, which obstacle the return came
    /// from ([`Sim::range_sources`]: the first obstacle along the beam from the true pose),
    /// and for a wall where on it (true pose, reading as measured).
    fn mark(&mut self, sim: &Sim) {
        let step = sim.step_index();
        let pose = sim.pose();
        for ((source, reading), beam) in sim.range_sources().iter().zip(sim.ranges()).zip(sim.beams()) {
            let (Some(i), Some(d)) = (*source, *reading) else { continue };
            self.first[i].get_or_insert(step);
            if matches!(sim.world().obstacles()[i], crate::ObstacleSpec::Wall { .. }) {
                self.wall_returns.push((i, step, pose.body_to_world(beam.body_point(d))));
            }
        }
    }

    /// Steps between the first warning of a collision with obstacle `i` at `contact`
    /// (a point on its centre line) and `now`; `wall_half` is a wall's half thickness
    /// (returns lie on its surface), `None` for a cylinder.
    fn warning(&self, i: usize, contact: Vec2, wall_half: Option<f64>, now: usize) -> Option<usize> {
        let first = match wall_half {
            Some(h) => self
                .wall_returns
                .iter()
                .filter(|(o, _, q)| *o == i && (*q - contact).norm() <= WALL_WARNING_RADIUS_M + h)
                .map(|(_, s, _)| *s)
                .min(),
            None => self.first[i],
        };
        first.map(|s| now - s)
    }
}

/// The obstacle in contact with the vehicle disc at the end of a collision episode.
fn contact(sim: &Sim, seen: &Seen) -> Option<Contact> {
    let pose = sim.pose();
    let p = pose.position();
    let i = sim.world().disc_contact(p, sim.scenario().vehicle.body_radius)?;
    let spec = &sim.world().obstacles()[i];
    let kind = match spec {
        _ if spec.is_dynamic() => ObstacleKind::Moving,
        crate::ObstacleSpec::Cylinder { .. } => ObstacleKind::Static,
        crate::ObstacleSpec::Wall { .. } => ObstacleKind::Wall,
    };
    let q = sim.world().shape(i).nearest_centre_point(p);
    let v = q - p;
    let bearing = trinav_core::wrap_angle(v.y.atan2(v.x) - pose.yaw);
    let wall_half = matches!(spec, crate::ObstacleSpec::Wall { .. }).then(|| spec.radius());
    Some(Contact {
        obstacle: i,
        kind,
        bearing,
        warning_steps: seen.warning(i, q, wall_half, sim.step_index()),
    })
}
