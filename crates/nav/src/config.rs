//! Configuration of the navigation environment.

use crate::reward::RewardConfig;
use crate::state::DistanceScale;
use serde::{Deserialize, Serialize};
use trinav_core::error::{check_positive_at_most, check_range, ConfigError};
use trinav_grid::GridConfig;
use trinav_planners::SShapeConfig;
use trinav_sim::{DynamicsKind, Level, Suite, SuiteSize};

/// Which worlds training episodes are drawn from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum WorldDistribution {
    /// The paper's training world: 20 x 20 m with 16 static cylinders of radius 0.2 m,
    /// a new layout and target every episode.
    #[default]
    PaperTraining,
    /// Suite cells, drawn uniformly; layout seeds come from a range disjoint from the
    /// evaluation seeds (offset 2^32), so no test layout is ever trained on.
    Suite {
        /// Which suite's rules (`paper`, the default, `paper-v1` or `dense`).
        #[serde(default)]
        suite: Suite,
        /// Cells as (size, level).
        cells: Vec<(SuiteSize, Level)>,
    },
    /// Random layouts of the paper's 1.63 x 2.0 m lab room with its walls
    /// (`trinav_sim::lab_world`; layout seeds offset as for `Suite`).
    Lab,
    /// Domain randomisation over kinds of world: each episode draws one of `suites`
    /// uniformly (list one twice to weight it double), then one of `cells` uniformly, then
    /// a training layout as for `Suite`. A policy trained on one suite's cylinders never
    /// sees a wall or a thin post; this is how it does.
    Mix {
        /// The suites and families drawn from (at least one).
        suites: Vec<Suite>,
        /// Cells as (size, level), shared by every suite.
        cells: Vec<(SuiteSize, Level)>,
    },
}

/// Domain randomisation applied to each training episode (all off by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Randomization {
    /// Range noise std (m), overrides the scenario when set.
    pub range_noise_std: Option<f64>,
    /// Dropout probability per reading, overrides the scenario when set.
    pub dropout_prob: Option<f64>,
    /// Pose noise std in x and y (m), overrides the scenario when set.
    pub pose_noise_xy_std: Option<f64>,
    /// Pose noise std in yaw (rad), overrides the scenario when set.
    pub pose_noise_yaw_std: Option<f64>,
    /// Yaw-rate time constant of the kinematic model drawn uniformly from [lo, hi] (s).
    pub yaw_time_constant_s: Option<(f64, f64)>,
    /// Obstacle speeds scaled by a factor drawn uniformly from [lo, hi].
    pub obstacle_speed_scale: Option<(f64, f64)>,
    /// Command latency (s) drawn uniformly from [lo, hi] per episode, overriding the
    /// scenario's `vehicle.command_latency_s`: a real link delivers each command tens of
    /// milliseconds after it is issued.
    pub command_latency_s: Option<(f64, f64)>,
    /// Curriculum beyond the paper: an extra static cylinder on the straight line to the
    /// episode's target, in a fraction of the episodes (off by default).
    pub blocker: Option<Blocker>,
    /// Curriculum beyond the paper: a wall along the start heading, close beside the
    /// vehicle, in a fraction of the episodes (off by default).
    pub side_wall: Option<SideWall>,
}

/// An extra static cylinder placed on the straight line from the start to the episode's
/// target, so that head-on encounters (rare among randomly placed obstacles, and the
/// single-obstacle test of issue 5) are part of training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Blocker {
    /// Probability per episode (in [0, 1], default 0.5).
    pub prob: f64,
    /// Position along the start-target segment as a fraction drawn uniformly from
    /// [lo, hi] (each in [0, 1], lo <= hi; default [0.3, 0.7]).
    pub along: (f64, f64),
    /// Distance from the start (m) below which the fraction is raised, so the vehicle
    /// never starts inside it or too close to turn (in [0, 10], default 0.6).
    pub min_from_start_m: f64,
    /// Lateral offset from the line drawn uniformly from [-v, v] (m, in [0, 2], default 0.1).
    pub lateral_m: f64,
    /// Radius (m, in (0, 2], default 0.2, the paper's cylinders).
    pub radius: f64,
}

impl Default for Blocker {
    fn default() -> Self {
        Self { prob: 0.5, along: (0.3, 0.7), min_from_start_m: 0.6, lateral_m: 0.1, radius: 0.2 }
    }
}

impl Blocker {
    /// Validates ranges; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("randomization.blocker.prob", self.prob, 0.0, 1.0)?;
        check_range("randomization.blocker.along", self.along.0, 0.0, 1.0)?;
        check_range("randomization.blocker.along", self.along.1, self.along.0, 1.0)?;
        check_range("randomization.blocker.min_from_start_m", self.min_from_start_m, 0.0, 10.0)?;
        check_range("randomization.blocker.lateral_m", self.lateral_m, 0.0, 2.0)?;
        check_positive_at_most("randomization.blocker.radius", self.radius, 2.0)?;
        Ok(())
    }
}

/// A wall parallel to the start heading on a random side, its surface a short distance
/// from the vehicle, so that a close side reading (rare where starts keep clear of
/// everything, and one of the reaction checks) is part of training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SideWall {
    /// Probability per episode (in [0, 1], default 0.3).
    pub prob: f64,
    /// Distance from the start to the wall's surface (m), drawn uniformly from [lo, hi]
    /// (in [0.08, 2], lo <= hi; default [0.1, 0.3]; the vehicle's disc is 0.07 m).
    pub lateral_m: (f64, f64),
    /// Length ahead of the start (m), drawn uniformly from [lo, hi] (in (0, 10], lo <= hi;
    /// default [0.6, 1.5]).
    pub length_m: (f64, f64),
    /// How far the wall reaches behind the start (m, in [0, 2], default 0.2), so the
    /// first reading already sees it.
    pub behind_m: f64,
    /// Thickness (m, in (0, 0.5], default 0.1, the lab room's walls).
    pub thickness_m: f64,
}

impl Default for SideWall {
    fn default() -> Self {
        Self { prob: 0.3, lateral_m: (0.1, 0.3), length_m: (0.6, 1.5), behind_m: 0.2, thickness_m: 0.1 }
    }
}

impl SideWall {
    /// Validates ranges; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("randomization.side_wall.prob", self.prob, 0.0, 1.0)?;
        check_range("randomization.side_wall.lateral_m", self.lateral_m.0, 0.08, 2.0)?;
        check_range("randomization.side_wall.lateral_m", self.lateral_m.1, self.lateral_m.0, 2.0)?;
        check_positive_at_most("randomization.side_wall.length_m", self.length_m.0, 10.0)?;
        check_range("randomization.side_wall.length_m", self.length_m.1, self.length_m.0, 10.0)?;
        check_range("randomization.side_wall.behind_m", self.behind_m, 0.0, 2.0)?;
        check_positive_at_most("randomization.side_wall.thickness_m", self.thickness_m, 0.5)?;
        Ok(())
    }
}

impl Randomization {
    /// Validates ranges.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(v) = self.range_noise_std {
            check_range("randomization.range_noise_std", v, 0.0, 1.0)?;
        }
        if let Some(v) = self.dropout_prob {
            check_range("randomization.dropout_prob", v, 0.0, 1.0)?;
        }
        if let Some(v) = self.pose_noise_xy_std {
            check_range("randomization.pose_noise_xy_std", v, 0.0, 1.0)?;
        }
        if let Some(v) = self.pose_noise_yaw_std {
            check_range("randomization.pose_noise_yaw_std", v, 0.0, 1.0)?;
        }
        for (name, r, lo, hi) in [
            ("randomization.yaw_time_constant_s", self.yaw_time_constant_s, 1e-3, 2.0),
            ("randomization.obstacle_speed_scale", self.obstacle_speed_scale, 0.0, 10.0),
            ("randomization.command_latency_s", self.command_latency_s, 0.0, 1.0),
        ] {
            if let Some((a, b)) = r {
                check_range(name, a, lo, hi)?;
                check_range(name, b, a, hi)?;
            }
        }
        if let Some(b) = &self.blocker {
            b.validate()?;
        }
        if let Some(w) = &self.side_wall {
            w.validate()?;
        }
        Ok(())
    }
}

/// The navigation environment's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavEnvConfig {
    /// Training worlds (default: the paper's).
    pub world: WorldDistribution,
    /// Vehicle model (default kinematic).
    pub dynamics: DynamicsKind,
    /// Include the behavior grid map in the state (default true: 68 inputs).
    pub use_map: bool,
    /// Grid map parameters (default: the paper's).
    pub grid: GridConfig,
    /// Reward.
    pub reward: RewardConfig,
    /// How l is scaled (default: workspace diagonal).
    pub distance_scale: DistanceScale,
    /// Apply S-shape active sensing inside the environment during training (default none).
    pub sshape: Option<SShapeConfig>,
    /// Apply the scenario's sensor noise model (default true).
    pub sensor_noise: bool,
    /// Domain randomisation.
    pub randomization: Randomization,
    /// State Psi(t), Psi(t-1) as the signed bearing error e / pi in [-1, 1] instead of
    /// SPEC 8's |e| / pi (beyond the paper; default false). The reward's nu_angle always
    /// uses |e| / pi.
    pub signed_bearing: bool,
    /// With the map, also give the policy the normalised ranges at t and t-1 after the
    /// 68 inputs (74 with three beams; beyond the paper; default false).
    pub map_with_ranges: bool,
    /// The teacher whose commands the imitation term (`PpoConfig::bc_coef`) pulls the
    /// policy towards (beyond the paper; default none). It only labels states; the
    /// environment's dynamics, observations and rewards are the same with or without it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub teacher: Option<crate::teacher::TeacherConfig>,
    /// Also give the policy the normalised ranges of this many steps before t-1
    /// (t-2 ... t-1-k), after every other input except the previous command (beyond the
    /// paper; range [0, 8], default 0).
    #[serde(skip_serializing_if = "is_zero_usize")]
    pub range_history: usize,
    /// Also give the policy the last applied yaw-rate command / r_max, the last input
    /// (beyond the paper; default false).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub previous_command: bool,
    /// Also give the policy the remembered ranges ([`crate::state::MemoryRanges`]: the
    /// nearest return of the last seconds in each sector around it), the last inputs
    /// (beyond the paper; default none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub memory_ranges: Option<crate::state::MemoryRanges>,
    /// An asymmetric actor-critic: the critic also sees privileged state
    /// ([`crate::privileged`]: true relative positions and velocities of the nearest
    /// obstacles and walls, the workspace edges, the true target); the actor's inputs,
    /// and so the deployed policy, are unchanged (beyond the paper; default false).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub privileged_critic: bool,
    /// A curriculum over congestion: the training cells' levels open one at a time over
    /// the first part of the budget (beyond the paper; default none, every cell from the
    /// start). Needs `world.kind = "suite"` or `"mix"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_curriculum: Option<DensityCurriculum>,
    /// The shield's safety filter applied to the policy's commands inside the environment,
    /// after S-shape (beyond the paper; default none). A policy trained with it is meant to
    /// fly behind it (`policy:DIR+shield` with the same settings).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shield: Option<trinav_planners::ShieldConfig>,
    /// How the hold anchors are built ([`HoldAnchors`]); read only by the anchor term
    /// (`PpoConfig::anchor_coef`).
    #[serde(skip_serializing_if = "HoldAnchors::is_default")]
    pub hold_anchors: HoldAnchors,
}

/// The hold anchors (`NavEnv`'s `Env::anchors`): states with nothing in range and the
/// target dead ahead (or within `dead_zone_rad` of it), each with the command 0. `worlds`
/// worlds are drawn from the training distribution with a fixed seed, emptied of every
/// obstacle, and flown straight at the target for `steps` steps, noise off, through the
/// env's own observer; every `every`-th state is an anchor. With a dead zone each world is
/// also flown with the start heading off by -dead_zone_rad and +dead_zone_rad. With
/// `keep_walls` only the cylinders are removed: a room's walls stay in view, as they do in
/// every state of a policy trained in rooms, and a world whose straight line from the start
/// to the target passes within [`HOLD_WALL_CLEARANCE_M`] of a wall is skipped (the next one
/// is drawn), so the line is still clear.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HoldAnchors {
    /// Worlds flown (range [1, 256], default 8).
    pub worlds: usize,
    /// Steps flown in each (range [1, 64], default 8).
    pub steps: usize,
    /// Every how many steps a state is kept (range [1, steps], default 2).
    pub every: usize,
    /// Half-width of the dead zone (rad; range [0, 0.2], default 0: dead ahead only).
    pub dead_zone_rad: f64,
    /// Keep the worlds' walls (default false: every obstacle is removed).
    pub keep_walls: bool,
}

/// Smallest surface distance (m) from the start-target line to a wall kept by
/// [`HoldAnchors::keep_walls`]: the body radius (0.07 m) with a margin.
pub const HOLD_WALL_CLEARANCE_M: f64 = 0.2;

impl Default for HoldAnchors {
    fn default() -> Self {
        HoldAnchors { worlds: 8, steps: 8, every: 2, dead_zone_rad: 0.0, keep_walls: false }
    }
}

impl HoldAnchors {
    fn is_default(&self) -> bool {
        *self == HoldAnchors::default()
    }

    /// Checks the ranges; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let int = |field: &str, v: usize, hi: usize| {
            if (1..=hi).contains(&v) {
                Ok(())
            } else {
                Err(ConfigError::new(field, format!("{v} is outside the allowed range [1, {hi}]")))
            }
        };
        int("hold_anchors.worlds", self.worlds, 256)?;
        int("hold_anchors.steps", self.steps, 64)?;
        int("hold_anchors.every", self.every, self.steps)?;
        if !(0.0..=0.2).contains(&self.dead_zone_rad) {
            return Err(ConfigError::new(
                "hold_anchors.dead_zone_rad",
                format!("{} is outside the allowed range [0, 0.2]", self.dead_zone_rad),
            ));
        }
        Ok(())
    }
}

/// Opens the training cells' congestion levels one at a time: with the n distinct levels
/// of `world.cells` in order, at training progress p only the lowest
/// 1 + floor(p / `until` * (n - 1)) of them are drawn (at most n), so the densest level
/// joins at p = `until`. Episodes outside training (evaluation) draw every cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DensityCurriculum {
    /// Fraction of the budget after which every level is drawn (range (0, 1]).
    pub until: f64,
}

impl DensityCurriculum {
    /// How many of `n_levels` distinct levels are open at training progress `progress`.
    pub fn open_levels(&self, n_levels: usize, progress: f64) -> usize {
        if n_levels <= 1 || progress >= self.until {
            return n_levels;
        }
        let k = 1 + (progress.max(0.0) / self.until * (n_levels - 1) as f64).floor() as usize;
        k.min(n_levels)
    }

    /// The cells of `cells` open at training progress `progress`, in their order.
    pub fn open_cells(&self, cells: &[(SuiteSize, Level)], progress: f64) -> Vec<(SuiteSize, Level)> {
        let mut levels: Vec<Level> = cells.iter().map(|c| c.1).collect();
        levels.sort_by_key(|l| l.index());
        levels.dedup();
        let open = &levels[..self.open_levels(levels.len(), progress)];
        cells.iter().copied().filter(|c| open.contains(&c.1)).collect()
    }
}

fn is_zero_usize(v: &usize) -> bool {
    *v == 0
}

impl Default for NavEnvConfig {
    fn default() -> Self {
        Self {
            world: WorldDistribution::PaperTraining,
            dynamics: DynamicsKind::Kinematic,
            use_map: true,
            grid: GridConfig::default(),
            reward: RewardConfig::default(),
            distance_scale: DistanceScale::WorkspaceDiagonal,
            sshape: None,
            sensor_noise: true,
            randomization: Randomization::default(),
            signed_bearing: false,
            map_with_ranges: false,
            teacher: None,
            range_history: 0,
            previous_command: false,
            memory_ranges: None,
            privileged_critic: false,
            density_curriculum: None,
            shield: None,
            hold_anchors: HoldAnchors::default(),
        }
    }
}

impl NavEnvConfig {
    /// Validates every part; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.grid.validate().map_err(|e| ConfigError::new("grid", e.to_string()))?;
        self.reward.validate()?;
        self.distance_scale.validate()?;
        if let Some(s) = &self.sshape {
            s.validate().map_err(|e| e.within("sshape"))?;
        }
        self.randomization.validate()?;
        if let Some(s) = &self.shield {
            s.validate()?;
        }
        if let Some(t) = &self.teacher {
            t.validate()?;
        }
        if let Some(m) = &self.memory_ranges {
            m.validate()?;
        }
        self.hold_anchors.validate()?;
        if self.range_history > 8 {
            return Err(ConfigError::new(
                "range_history",
                format!("{} is outside the allowed range [0, 8]", self.range_history),
            ));
        }
        if let WorldDistribution::Suite { cells, .. } | WorldDistribution::Mix { cells, .. } = &self.world {
            if cells.is_empty() {
                return Err(ConfigError::new("world.cells", "at least one (size, level) cell is required"));
            }
        }
        if let Some(c) = &self.density_curriculum {
            if !(c.until > 0.0 && c.until <= 1.0) {
                return Err(ConfigError::new(
                    "density_curriculum.until",
                    format!("{} is outside the allowed range (0, 1]", c.until),
                ));
            }
            if !matches!(self.world, WorldDistribution::Suite { .. } | WorldDistribution::Mix { .. }) {
                return Err(ConfigError::new(
                    "density_curriculum",
                    "needs world.kind = \"suite\" or \"mix\" (the levels of world.cells)",
                ));
            }
        }
        if let WorldDistribution::Mix { suites, .. } = &self.world {
            if suites.is_empty() {
                return Err(ConfigError::new(
                    "world.suites",
                    format!("at least one suite is required (any of {})", Suite::names()),
                ));
            }
        }
        Ok(())
    }
}
