//! The navigation environment: simulator + behavior grid map + state + reward, behind
//! trinav-ppo's `Env` trait.

use crate::config::{NavEnvConfig, Randomization, WorldDistribution};
use crate::observer::Observer;
use crate::reward::{reward, StepEnd};
use crate::teacher::Teacher;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trinav_core::{geometry::point_segment_distance, ConfigError, Vec2};
use trinav_ppo::{Env, Step};
use trinav_sim::{Motion, ObstacleSpec, Scenario, Sim, SimOptions, Termination};

/// Layout seeds used for training suite cells start here, far from the evaluation seeds.
pub const TRAIN_LAYOUT_OFFSET: u64 = 1 << 32;

/// The navigation environment (one episode at a time; no auto-reset).
pub struct NavEnv {
    cfg: NavEnvConfig,
    sim: Option<Sim>,
    observer: Observer,
    obs_len: usize,
    r_min: f64,
    r_max: f64,
    last_outcome: Option<Termination>,
    teacher: Option<Teacher>,
    /// The command applied at the previous step (0 at the start of an episode), for the
    /// smoothness penalty.
    previous_applied: f64,
    /// The safety filter on the policy's commands (`NavEnvConfig::shield`).
    shield: Option<trinav_planners::SafetyFilter>,
    /// The cells the density curriculum has open (None: every cell; the default, and
    /// what an env the trainer never tells its progress keeps).
    open_cells: Option<Vec<(trinav_sim::SuiteSize, trinav_sim::Level)>>,
}

impl NavEnv {
    /// Builds the environment; validates the configuration.
    pub fn new(cfg: NavEnvConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        // Beam layout and bounds come from the default vehicle and sensors, which every
        // training world uses; a world with other beams is refused at reset.
        let probe = sample_world(&cfg.world, &mut ChaCha8Rng::seed_from_u64(0)).0;
        let observer = Observer::new(
            cfg.use_map.then(|| cfg.grid.clone()),
            &probe.sensors.beams,
            probe.sensors.max_range,
        )
        .map_err(|e| ConfigError::new("grid", e.to_string()))?
        // F(t) is weighted by c3; with c3 = 0 its grid pass is skipped.
        .with_grid_stats(cfg.reward.c3 != 0.0)
        .with_signed_bearing(cfg.signed_bearing)
        .with_ranges_after_map(cfg.map_with_ranges)
        .with_range_history(cfg.range_history)
        .with_previous_command(cfg.previous_command, crate::learned::PREVIOUS_COMMAND_SCALE)
        .with_memory_ranges(cfg.memory_ranges)?;
        let teacher = cfg.teacher.as_ref().map(Teacher::new).transpose()?;
        let shield = cfg.shield.map(trinav_planners::SafetyFilter::new).transpose()?;
        Ok(Self {
            teacher,
            previous_applied: 0.0,
            shield,
            obs_len: observer.obs_len(),
            observer,
            r_min: probe.vehicle.r_min,
            r_max: probe.vehicle.r_max,
            sim: None,
            cfg,
            last_outcome: None,
            open_cells: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &NavEnvConfig {
        &self.cfg
    }

    /// The running simulator (after the first reset).
    pub fn sim(&self) -> Option<&Sim> {
        self.sim.as_ref()
    }

    /// Outcome of the last finished episode.
    pub fn last_outcome(&self) -> Option<Termination> {
        self.last_outcome
    }

    /// The observer (grid map and state builder).
    pub fn observer(&self) -> &Observer {
        &self.observer
    }
}

/// Draws a training world and a target index, from every cell of `dist`.
pub fn sample_world(dist: &WorldDistribution, rng: &mut ChaCha8Rng) -> (Scenario, usize) {
    sample_world_from(dist, None, rng)
}

/// [`sample_world`] drawing the suite cell from `cells` instead of `dist`'s own (a
/// curriculum's open cells; ignored by worlds that are not suite cells).
pub fn sample_world_from(
    dist: &WorldDistribution,
    cells: Option<&[(trinav_sim::SuiteSize, trinav_sim::Level)]>,
    rng: &mut ChaCha8Rng,
) -> (Scenario, usize) {
    let scenario = match dist {
        WorldDistribution::PaperTraining => trinav_sim::training_world(rng.random()),
        WorldDistribution::Suite { suite, cells: all } => training_cell(*suite, cells.unwrap_or(all), rng),
        WorldDistribution::Lab => trinav_sim::lab_world(training_layout(rng)),
        WorldDistribution::Mix { suites, cells: all } => {
            let suite = suites[rng.random_range(0..suites.len())];
            training_cell(suite, cells.unwrap_or(all), rng)
        }
    };
    let target = rng.random_range(0..scenario.targets.len());
    (scenario, target)
}

/// One of `cells` of `suite`, uniformly, with a training layout.
fn training_cell(
    suite: trinav_sim::Suite,
    cells: &[(trinav_sim::SuiteSize, trinav_sim::Level)],
    rng: &mut ChaCha8Rng,
) -> Scenario {
    let (size, level) = cells[rng.random_range(0..cells.len())];
    suite.cell(size, level, training_layout(rng))
}

/// A training layout seed: offset by 2^32, so no evaluation layout is ever trained on.
fn training_layout(rng: &mut ChaCha8Rng) -> u64 {
    TRAIN_LAYOUT_OFFSET + rng.random_range(0..u32::MAX as u64)
}

/// Applies domain randomisation (and the blocker curriculum, which needs the episode's
/// target index) to a scenario.
pub fn randomize(s: &mut Scenario, target: usize, r: &Randomization, rng: &mut ChaCha8Rng) {
    if let Some(v) = r.range_noise_std {
        s.sensors.range_noise_std = v;
    }
    if let Some(v) = r.dropout_prob {
        s.sensors.dropout_prob = v;
    }
    if let Some(v) = r.pose_noise_xy_std {
        s.sensors.pose_noise_xy_std = v;
    }
    if let Some(v) = r.pose_noise_yaw_std {
        s.sensors.pose_noise_yaw_std = v;
    }
    if let Some(range) = r.yaw_time_constant_s {
        s.vehicle.kinematic.yaw_time_constant_s = uniform(range, rng);
    }
    if let Some(range) = r.obstacle_speed_scale {
        let k = uniform(range, rng);
        for o in s.obstacles.iter_mut() {
            if let ObstacleSpec::Cylinder { motion: Some(m), .. } = o {
                match m {
                    Motion::Linear { speed, .. } | Motion::Pendulum { speed, .. } => {
                        *speed = (*speed * k).max(1e-3)
                    }
                }
            }
        }
    }
    if let Some(range) = r.command_latency_s {
        s.vehicle.command_latency_s = uniform(range, rng);
    }
    if let Some(b) = &r.blocker {
        // Draws happen whether or not the blocker is placed, so one episode's choice does
        // not shift the others' randomness.
        let place = rng.random::<f64>() < b.prob;
        let u: f64 = rng.random();
        let w: f64 = rng.random();
        let start = Vec2::new(s.start.x, s.start.y);
        let goal = Vec2::new(s.targets[target].x, s.targets[target].y);
        let len = (goal - start).norm();
        if place && len > 0.0 {
            let dir = (goal - start) * (1.0 / len);
            let normal = Vec2::new(-dir.y, dir.x);
            let frac = b.along.0 + (b.along.1 - b.along.0) * u;
            let along = (frac * len).max(b.min_from_start_m);
            let lateral = b.lateral_m * (2.0 * w - 1.0);
            let c = start + dir * along + normal * lateral;
            // Never on the start or any target (a scenario with a target inside an
            // obstacle is invalid, and small rooms put the other targets near this line):
            // the vehicle disc and the capture discs stay clear of it (otherwise the
            // episode is left without a blocker).
            let clear_start = (c - start).norm() > b.radius + 0.2;
            let clear_targets =
                s.targets.iter().all(|t| (c - Vec2::new(t.x, t.y)).norm() > b.radius + t.radius + 0.1);
            if clear_start && clear_targets {
                s.obstacles.push(ObstacleSpec::cylinder(c.x, c.y, b.radius));
            }
        }
    }
    if let Some(w) = &r.side_wall {
        // As for the blocker: every draw happens whether or not the wall is placed.
        let place = rng.random::<f64>() < w.prob;
        let left = rng.random::<bool>();
        let lateral = w.lateral_m.0 + (w.lateral_m.1 - w.lateral_m.0) * rng.random::<f64>();
        let length = w.length_m.0 + (w.length_m.1 - w.length_m.0) * rng.random::<f64>();
        if place {
            let start = Vec2::new(s.start.x, s.start.y);
            let ahead = Vec2::new(s.start.yaw.cos(), s.start.yaw.sin());
            let side = Vec2::new(-ahead.y, ahead.x) * if left { 1.0 } else { -1.0 };
            let centre = start + side * (lateral + 0.5 * w.thickness_m);
            let (a, b) = (centre - ahead * w.behind_m, centre + ahead * length);
            // Never over a target: the capture disc and a margin stay clear of it.
            let clear_targets = s.targets.iter().all(|t| {
                point_segment_distance(Vec2::new(t.x, t.y), a, b) > 0.5 * w.thickness_m + t.radius + 0.1
            });
            if clear_targets {
                s.obstacles.push(ObstacleSpec::wall(a, b, w.thickness_m));
            }
        }
    }
}

/// A draw from `[lo, hi]`; an empty range is its value and takes no draw.
fn uniform((lo, hi): (f64, f64), rng: &mut ChaCha8Rng) -> f64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

const ANCHOR_SEED: u64 = 0x616e_6368_6f72;

/// The hold anchors ([`crate::config::HoldAnchors`]): states with nothing in range and
/// the target (nearly) dead ahead, each with the command 0. Holding straight is the best
/// command there whatever else the state holds; a state without the bearing's sign (the
/// paper's |e| / pi) cannot tell it otherwise, since once it drifts the same state stands
/// for the target off to either side.
fn hold_anchors(env: &NavEnv) -> Vec<trinav_ppo::Anchor> {
    let h = env.cfg.hold_anchors;
    let mut rng = ChaCha8Rng::seed_from_u64(ANCHOR_SEED);
    let offsets: &[f64] = if h.dead_zone_rad > 0.0 { &[0.0, -1.0, 1.0] } else { &[0.0] };
    let mut out = Vec::new();
    let (mut kept, mut drawn) = (0, 0);
    // With walls kept a world may be skipped; the draws are bounded so a distribution whose
    // lines all pass by walls ends with fewer anchors (none is refused by the trainer).
    while kept < h.worlds && drawn < HOLD_MAX_DRAWS_PER_WORLD * h.worlds {
        drawn += 1;
        let (mut world, target) = sample_world(&env.cfg.world, &mut rng);
        if h.keep_walls {
            world.obstacles.retain(|o| matches!(o, ObstacleSpec::Wall { .. }));
            if !line_clear_of_walls(&world, target) {
                continue;
            }
        } else {
            world.obstacles.clear();
        }
        kept += 1;
        for k in offsets {
            let mut sc = world.clone();
            let t = &sc.targets[target];
            sc.start.yaw =
                trinav_core::wrap_angle((t.y - sc.start.y).atan2(t.x - sc.start.x) + k * h.dead_zone_rad);
            hold_flight(env, &sc, target, &h, &mut out);
        }
    }
    out
}

/// How many worlds [`hold_anchors`] draws at most per world it keeps.
const HOLD_MAX_DRAWS_PER_WORLD: usize = 16;

/// Whether the straight line from `sc`'s start to its target `target` stays at least
/// `HOLD_WALL_CLEARANCE_M` from every obstacle of `sc` (sampled every 0.02 m).
fn line_clear_of_walls(sc: &Scenario, target: usize) -> bool {
    let world = trinav_sim::World::new(sc.workspace, &sc.obstacles);
    let a = Vec2::new(sc.start.x, sc.start.y);
    let b = Vec2::new(sc.targets[target].x, sc.targets[target].y);
    let n = ((b - a).norm() / 0.02).ceil().max(1.0) as usize;
    (0..=n).all(|i| {
        let p = a + (b - a) * (i as f64 / n as f64);
        world.clearance(p).is_none_or(|(_, surface)| surface >= crate::config::HOLD_WALL_CLEARANCE_M)
    })
}

/// One straight flight of [`hold_anchors`], its kept states appended to `out`.
fn hold_flight(
    env: &NavEnv,
    sc: &Scenario,
    target: usize,
    h: &crate::config::HoldAnchors,
    out: &mut Vec<trinav_ppo::Anchor>,
) {
    let opts = SimOptions { dynamics: env.cfg.dynamics, sensor_noise: false, seed: 0 };
    let mut sim = Sim::new(sc, target, &opts).expect("a generated world without obstacles is valid");
    let mut observer = env.observer.clone();
    let mut obs = vec![0.0f32; env.obs_len];
    let pose = sim.estimated_pose();
    let d0 = (sim.target() - pose.position()).norm();
    let divisor = env.cfg.distance_scale.divisor(workspace_diagonal(sc), d0);
    observer.reset(sim.time(), pose, sim.ranges(), sim.target(), divisor, &mut obs);
    for k in 0..h.steps {
        if k % h.every == 0 {
            out.push(trinav_ppo::Anchor { obs: obs.clone(), action: vec![0.0] });
        }
        let report = sim.step(0.0).expect("a zero command is always accepted");
        if report.termination.is_some() {
            break;
        }
        observer.set_last_command(0.0);
        observer.observe(sim.time(), sim.estimated_pose(), sim.ranges(), sim.target(), &mut obs);
    }
}

fn workspace_diagonal(s: &Scenario) -> f64 {
    s.workspace.width().hypot(s.workspace.height())
}

impl Env for NavEnv {
    fn obs_dim(&self) -> usize {
        self.obs_len
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn action_low(&self) -> Vec<f32> {
        vec![self.r_min as f32]
    }
    fn action_high(&self) -> Vec<f32> {
        vec![self.r_max as f32]
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut scenario, target) = sample_world_from(&self.cfg.world, self.open_cells.as_deref(), &mut rng);
        randomize(&mut scenario, target, &self.cfg.randomization, &mut rng);
        let opts = SimOptions {
            dynamics: self.cfg.dynamics,
            sensor_noise: self.cfg.sensor_noise,
            seed: rng.random(),
        };
        // Generated worlds are valid by construction (the suite generator is property
        // tested); a failure here is a bug in the generator, not user input.
        let sim = Sim::new(&scenario, target, &opts).expect("generated training world is valid");
        let pose = sim.estimated_pose();
        let d0 = (sim.target() - pose.position()).norm();
        let divisor = self.cfg.distance_scale.divisor(workspace_diagonal(&scenario), d0);
        self.observer.reset(sim.time(), pose, sim.ranges(), sim.target(), divisor, obs);
        if let Some(t) = &mut self.teacher {
            t.reset(&sim);
        }
        if let Some(f) = &mut self.shield {
            f.reset();
        }
        self.previous_applied = 0.0;
        self.sim = Some(sim);
    }

    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        let sim = self.sim.as_mut().expect("reset() before step()");
        let mut r = action[0] as f64;
        if let Some(s) = &self.cfg.sshape {
            if r.abs() < s.epsilon {
                r = s.sweep(sim.time(), self.r_min, self.r_max);
            }
        }
        if let Some(f) = &mut self.shield {
            r = f.filter(&sim.planner_input(), r);
        }
        let report = sim.step(r).expect("a clipped finite action is always accepted");
        let applied = r.clamp(self.r_min, self.r_max);
        let change = (applied - self.previous_applied).abs() / (self.r_max - self.r_min);
        self.previous_applied = applied;
        self.observer.set_last_command(applied);
        if let Some(t) = &mut self.teacher {
            t.after_step(r.clamp(self.r_min, self.r_max), sim);
        }
        let pose = sim.estimated_pose();
        let target = sim.target();
        let o = self.observer.observe(sim.time(), pose, sim.ranges(), target, obs);
        let end = match report.termination {
            Some(Termination::Success) => StepEnd::Success,
            Some(Termination::Collision) | Some(Termination::Exit) => StepEnd::Failure,
            _ => StepEnd::Running,
        };
        let grid = self.observer.uses_map().then_some(o.grid);
        let rw = reward(&self.cfg.reward, end, o.l_prev, o.l, o.psi, grid);
        // The smoothness penalty is added outside `reward`, which sees one step only; a
        // terminal step keeps its +-R_bar alone, as the shaping terms do.
        let smooth = if end == StepEnd::Running { self.cfg.reward.c_smooth * change } else { 0.0 };
        if let Some(t) = report.termination {
            self.last_outcome = Some(t);
        }
        Step {
            reward: (rw.total - smooth) as f32,
            terminated: matches!(end, StepEnd::Success | StepEnd::Failure),
            truncated: report.termination == Some(Termination::Timeout),
            success: report.termination.map(|t| t == Termination::Success),
        }
    }

    fn set_training_progress(&mut self, frac: f64) {
        if let (Some(c), WorldDistribution::Suite { cells, .. } | WorldDistribution::Mix { cells, .. }) =
            (&self.cfg.density_curriculum, &self.cfg.world)
        {
            self.open_cells = Some(c.open_cells(cells, frac));
        }
    }

    fn critic_extra_dim(&self) -> usize {
        if self.cfg.privileged_critic {
            crate::privileged::LEN
        } else {
            0
        }
    }

    fn critic_extra(&self, out: &mut [f32]) {
        if let Some(sim) = &self.sim {
            crate::privileged::features(sim, out);
        }
    }

    fn mirror(&self) -> Option<trinav_ppo::Mirror> {
        // The worlds are drawn from mirror-symmetric distributions and the reward is
        // symmetric; S-shape's sweep in training is the one part that is not.
        let (obs_source, obs_sign) = self.observer.mirror()?;
        Some(trinav_ppo::Mirror { obs_source, obs_sign, act_sign: vec![-1.0] })
    }

    fn anchors(&self) -> Vec<trinav_ppo::Anchor> {
        hold_anchors(self)
    }

    fn teacher_action(&mut self, out: &mut [f32]) -> bool {
        match (&mut self.teacher, &self.sim) {
            (Some(t), Some(sim)) if sim.termination().is_none() => {
                out[0] = t.action(sim) as f32;
                true
            }
            _ => false,
        }
    }
}
