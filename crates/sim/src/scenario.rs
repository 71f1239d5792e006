//! Scenarios as data: a TOML description of any world (see `docs/scenario-format.md`).

use crate::toml_path::TomlError;
use crate::{
    kinematic::KinematicConfig, obstacle::ObstacleSpec, quadrotor::QuadrotorConfig, sensor::SensorConfig,
    workspace::Workspace,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use trinav_core::{
    error::{check_finite, check_positive, check_range},
    ConfigError, Pose2, Vec2,
};

/// Default target capture radius (m).
pub const DEFAULT_CAPTURE_RADIUS: f64 = 0.1;

/// Errors from reading or validating a scenario. Every variant names the offending field.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario `{path}`")]
    Io {
        /// File path.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The text is not TOML.
    #[error("scenario TOML syntax error at line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Parser message.
        message: String,
    },
    /// The TOML has an unknown key, a missing key or a wrong type.
    #[error("invalid scenario field `{field}`: {message}")]
    Parse {
        /// Dotted path of the offending key (e.g. `obstacles[2].radiuss`).
        field: String,
        /// Parser message.
        message: String,
    },
    /// A value is out of range or the world is impossible (start inside an obstacle,
    /// target outside the workspace, ...).
    #[error(transparent)]
    Invalid(#[from] ConfigError),
}

impl ScenarioError {
    /// Dotted path of the offending field, when there is one.
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Io { .. } | ScenarioError::Syntax { .. } => None,
            ScenarioError::Parse { field, .. } => Some(field),
            ScenarioError::Invalid(e) => Some(&e.field),
        }
    }
}

/// Start pose (`[start]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// Heading (rad, in [-pi, pi], CCW from +x, default 0).
    #[serde(default)]
    pub yaw: f64,
}

impl StartPose {
    /// As a pose.
    pub fn pose(&self) -> Pose2 {
        Pose2::new(self.x, self.y, self.yaw)
    }
}

/// A target (`[[targets]]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// Capture radius (m, in (0, 10], default 0.1): success when the vehicle centre is
    /// this close.
    #[serde(default = "default_capture")]
    pub radius: f64,
}

fn default_capture() -> f64 {
    DEFAULT_CAPTURE_RADIUS
}

impl Target {
    /// Position.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// Vehicle settings (`[vehicle]`). The command interface is the same for every model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleConfig {
    /// Commanded forward body speed (m/s, in (0, 5], default 0.5).
    pub speed: f64,
    /// Commanded altitude (m, in (0, 10], default 0.3).
    pub altitude: f64,
    /// Collision disc radius (m, in [0, 1], default 0.07: Crazyflie propeller tips).
    pub body_radius: f64,
    /// Lowest yaw-rate command (rad/s, in [-10, 0), default -1).
    pub r_min: f64,
    /// Highest yaw-rate command (rad/s, in (0, 10], default 1).
    pub r_max: f64,
    /// Control period: each command is held this long (s, in (0, 1], default 0.1).
    pub dt: f64,
    /// Command latency (s, in [0, 1], default 0): a command takes effect this long after
    /// it is issued (the radio link and the firmware's queue on a real vehicle); until
    /// then the previous one holds. Written to files only when set.
    #[serde(skip_serializing_if = "is_zero")]
    pub command_latency_s: f64,
    /// Parameters of the `kinematic` model.
    pub kinematic: KinematicConfig,
    /// Parameters of the `quadrotor` model (`[vehicle.quadrotor]`, default: Crazyflie 2.1;
    /// see docs/quadrotor.md). Written to files only when it differs from the default.
    #[serde(skip_serializing_if = "is_default_quadrotor")]
    pub quadrotor: QuadrotorConfig,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_default_quadrotor(q: &QuadrotorConfig) -> bool {
    *q == QuadrotorConfig::default()
}

impl Default for VehicleConfig {
    fn default() -> Self {
        Self {
            speed: 0.5,
            altitude: 0.3,
            body_radius: 0.07,
            r_min: -1.0,
            r_max: 1.0,
            dt: 0.1,
            command_latency_s: 0.0,
            kinematic: KinematicConfig::default(),
            quadrotor: QuadrotorConfig::default(),
        }
    }
}

impl VehicleConfig {
    /// Validates; errors name `vehicle.<field>`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("vehicle.speed", self.speed)?;
        check_range("vehicle.speed", self.speed, 0.0, 5.0)?;
        check_positive("vehicle.altitude", self.altitude)?;
        check_range("vehicle.altitude", self.altitude, 0.0, 10.0)?;
        check_range("vehicle.body_radius", self.body_radius, 0.0, 1.0)?;
        check_range("vehicle.r_min", self.r_min, -10.0, 0.0)?;
        check_range("vehicle.r_max", self.r_max, 0.0, 10.0)?;
        if self.r_min >= 0.0 || self.r_max <= 0.0 {
            return Err(ConfigError::new("vehicle.r_min", "need r_min < 0 < r_max"));
        }
        check_positive("vehicle.dt", self.dt)?;
        check_range("vehicle.dt", self.dt, 0.0, 1.0)?;
        check_range("vehicle.command_latency_s", self.command_latency_s, 0.0, 1.0)?;
        self.kinematic.validate()?;
        self.quadrotor.validate().map_err(|e| e.within("vehicle.quadrotor"))
    }
}

/// Episode settings (`[episode]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Control steps before a timeout (1 to 10,000,000, default 512).
    pub max_steps: usize,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self { max_steps: 512 }
    }
}

/// Constant wind (`[wind]`, world frame). The kinematic model ignores it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindConfig {
    /// World x component (m/s, |wind| <= 20, default 0).
    pub x: f64,
    /// World y component (m/s, default 0).
    pub y: f64,
}

impl WindConfig {
    /// As a vector.
    pub fn vector(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// A complete world description. See `docs/scenario-format.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name used in traces and tables (default "scenario").
    #[serde(default = "default_name")]
    pub name: String,
    /// The rectangular workspace.
    pub workspace: Workspace,
    /// Start pose.
    pub start: StartPose,
    /// Targets (at least one); an episode flies to one of them.
    pub targets: Vec<Target>,
    /// Obstacles (default none).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Vehicle overrides.
    #[serde(default)]
    pub vehicle: VehicleConfig,
    /// Sensor overrides.
    #[serde(default)]
    pub sensors: SensorConfig,
    /// Episode settings.
    #[serde(default)]
    pub episode: EpisodeConfig,
    /// Wind.
    #[serde(default)]
    pub wind: WindConfig,
}

fn default_name() -> String {
    "scenario".into()
}

impl Scenario {
    /// An empty world of the given workspace with one target.
    pub fn empty(name: &str, workspace: Workspace, start: StartPose, target: Target) -> Scenario {
        Scenario {
            name: name.into(),
            workspace,
            start,
            targets: vec![target],
            obstacles: Vec::new(),
            vehicle: VehicleConfig::default(),
            sensors: SensorConfig::default(),
            episode: EpisodeConfig::default(),
            wind: WindConfig::default(),
        }
    }

    /// Parses and validates TOML.
    pub fn from_toml_str(s: &str) -> Result<Scenario, ScenarioError> {
        let sc: Scenario = crate::toml_path::from_str(s).map_err(|e| match e {
            TomlError::Syntax { line, column, message } => ScenarioError::Syntax { line, column, message },
            TomlError::Field { field, message } => ScenarioError::Parse { field, message },
        })?;
        sc.validate()?;
        Ok(sc)
    }

    /// Reads, parses and validates a TOML file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let s = std::fs::read_to_string(path)
            .map_err(|source| ScenarioError::Io { path: path.to_path_buf(), source })?;
        Scenario::from_toml_str(&s)
    }

    /// Serialises to TOML (parses back to an equal scenario).
    pub fn to_toml_string(&self) -> String {
        // Serialising plain data with string keys cannot fail.
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value and that the world is possible: the start and each target lie
    /// inside the workspace and clear of every obstacle (moving ones at t = 0 for the
    /// start).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.workspace.validate()?;
        self.vehicle.validate()?;
        self.sensors.validate()?;
        if !(1..=10_000_000).contains(&self.episode.max_steps) {
            return Err(ConfigError::new(
                "episode.max_steps",
                format!("{} is outside the allowed range [1, 10000000]", self.episode.max_steps),
            )
            .into());
        }
        check_finite("wind.x", self.wind.x)?;
        check_finite("wind.y", self.wind.y)?;
        if self.wind.vector().norm() > 20.0 {
            return Err(ConfigError::new("wind", "wind speed must be at most 20 m/s").into());
        }
        check_finite("start.x", self.start.x)?;
        check_finite("start.y", self.start.y)?;
        check_range("start.yaw", self.start.yaw, -std::f64::consts::PI, std::f64::consts::PI)?;
        let sp = Vec2::new(self.start.x, self.start.y);
        if !self.workspace.contains(sp) {
            return Err(ConfigError::new("start", "lies outside the workspace").into());
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            o.validate(&format!("obstacles[{i}]"))?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let d = o.shape_at(0.0).surface_distance(sp);
            if d < self.vehicle.body_radius {
                return Err(ConfigError::new(
                    "start",
                    format!(
                        "the vehicle disc (body_radius {} m) at the start overlaps obstacles[{i}] (surface distance {d:.3} m)",
                        self.vehicle.body_radius
                    ),
                )
                .into());
            }
        }
        if self.targets.is_empty() {
            return Err(ConfigError::new("targets", "at least one target is required").into());
        }
        for (k, t) in self.targets.iter().enumerate() {
            let f = format!("targets[{k}]");
            check_finite(&format!("{f}.x"), t.x)?;
            check_finite(&format!("{f}.y"), t.y)?;
            check_positive(&format!("{f}.radius"), t.radius)?;
            check_range(&format!("{f}.radius"), t.radius, 0.0, 10.0)?;
            if !self.workspace.contains(t.position()) {
                return Err(ConfigError::new(
                    f,
                    format!(
                        "({}, {}) lies outside the workspace [{}, {}] x [{}, {}]",
                        t.x,
                        t.y,
                        self.workspace.x_min,
                        self.workspace.x_max,
                        self.workspace.y_min,
                        self.workspace.y_max
                    ),
                )
                .into());
            }
            for (i, o) in self.obstacles.iter().enumerate() {
                if !o.is_dynamic()
                    && o.shape_at(0.0).surface_distance(t.position()) < self.vehicle.body_radius
                {
                    return Err(ConfigError::new(
                        f,
                        format!("is unreachable: it lies within obstacles[{i}]"),
                    )
                    .into());
                }
            }
        }
        Ok(())
    }
}
