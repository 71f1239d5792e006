//! Range sensors: any number of beams at any body angles and mount points, exact ray
//! casts, max range, explicit no-return, seeded Gaussian range noise and dropouts, and
//! optional pose noise for what the planner is told.

use crate::world::RayCaster;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_positive, check_range},
    Beam, ConfigError, Pose2, RangeReading, Vec2,
};

/// Default max range (m, VL53L1x class).
pub const DEFAULT_MAX_RANGE: f64 = 4.0;

fn default_beams() -> Vec<Beam> {
    Beam::default_three()
}

/// Sensor configuration (the `[sensors]` table of a scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Beams in reading order (body frame FLU; default front 0, left +pi/2, right -pi/2,
    /// all mounted at the body origin). 1 to 64 beams.
    #[serde(default = "default_beams")]
    pub beams: Vec<Beam>,
    /// Max range (m, in (0, 100], default 4.0). Hits farther away are "no return"; a hit
    /// exactly at max range is returned.
    pub max_range: f64,
    /// Standard deviation of the additive Gaussian range noise (m, in [0, 1], default
    /// 0.02). A noisy reading is clamped at 0; one beyond max range becomes no return.
    pub range_noise_std: f64,
    /// Probability that a reading drops out (no return) (in [0, 1], default 0).
    pub dropout_prob: f64,
    /// Standard deviation of the Gaussian noise on the x and y the planner is told (m, in
    /// [0, 1], default 0).
    pub pose_noise_xy_std: f64,
    /// Standard deviation of the Gaussian noise on the yaw the planner is told (rad, in
    /// [0, 1], default 0).
    pub pose_noise_yaw_std: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            beams: default_beams(),
            max_range: DEFAULT_MAX_RANGE,
            range_noise_std: 0.02,
            dropout_prob: 0.0,
            pose_noise_xy_std: 0.0,
            pose_noise_yaw_std: 0.0,
        }
    }
}

impl SensorConfig {
    /// Validates; errors name `sensors.<field>`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.beams.is_empty() || self.beams.len() > 64 {
            return Err(ConfigError::new(
                "sensors.beams",
                format!("{} beams given; 1 to 64 are allowed", self.beams.len()),
            ));
        }
        for (i, b) in self.beams.iter().enumerate() {
            b.validate(&format!("sensors.beams[{i}]"))?;
        }
        check_positive("sensors.max_range", self.max_range)?;
        check_range("sensors.max_range", self.max_range, 0.0, 100.0)?;
        check_range("sensors.range_noise_std", self.range_noise_std, 0.0, 1.0)?;
        check_range("sensors.dropout_prob", self.dropout_prob, 0.0, 1.0)?;
        check_range("sensors.pose_noise_xy_std", self.pose_noise_xy_std, 0.0, 1.0)?;
        check_range("sensors.pose_noise_yaw_std", self.pose_noise_yaw_std, 0.0, 1.0)?;
        Ok(())
    }
}

/// A set of range beams with a noise model.
#[derive(Debug, Clone)]
pub struct RangeSensor {
    cfg: SensorConfig,
    noisy: bool,
}

impl RangeSensor {
    /// A sensor; with `noisy == false` every noise term (range, dropout, pose) is off.
    pub fn new(cfg: SensorConfig, noisy: bool) -> Self {
        Self { cfg, noisy }
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.cfg
    }

    /// Whether noise is applied.
    pub fn noisy(&self) -> bool {
        self.noisy
    }

    /// A beam's ray in the world from `pose`: (origin at the mount point, unit direction).
    pub fn beam_ray(pose: &Pose2, beam: &Beam) -> (Vec2, Vec2) {
        (pose.body_to_world(Vec2::new(beam.mount_x, beam.mount_y)), Vec2::from_angle(pose.yaw + beam.angle))
    }

    /// Reads every beam from the true `pose` into `out` (cleared first), and into `sources`
    /// (cleared first) the index of the obstacle each returned reading came from (`None`
    /// where the reading is no return, dropouts included; noise changes the distance, not
    /// the surface). When noisy, draws exactly two random numbers per beam whether or not
    /// it hits, so the noise stream stays aligned across worlds.
    pub fn read(
        &self,
        world: &dyn RayCaster,
        pose: &Pose2,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<RangeReading>,
        sources: &mut Vec<Option<usize>>,
    ) {
        out.clear();
        sources.clear();
        let c = self.cfg.max_range;
        for beam in &self.cfg.beams {
            let (o, d) = Self::beam_ray(pose, beam);
            let hit = world.cast_hit(o, d, c);
            let reading = if !self.noisy {
                hit.map(|(_, t)| t)
            } else {
                let n: f64 = StandardNormal.sample(rng);
                let drop = rng.random::<f64>() < self.cfg.dropout_prob;
                match hit {
                    _ if drop => None,
                    None => None,
                    Some((_, t)) => {
                        let t = (t + self.cfg.range_noise_std * n).max(0.0);
                        (t <= c).then_some(t)
                    }
                }
            };
            out.push(reading);
            sources.push(reading.and(hit.map(|(i, _)| i)));
        }
    }

    /// The pose the planner is told: the true pose plus seeded Gaussian noise (when noisy).
    /// Draws exactly three numbers when noisy.
    pub fn estimate_pose(&self, pose: &Pose2, rng: &mut ChaCha8Rng) -> Pose2 {
        if !self.noisy {
            return *pose;
        }
        let nx: f64 = StandardNormal.sample(rng);
        let ny: f64 = StandardNormal.sample(rng);
        let nyaw: f64 = StandardNormal.sample(rng);
        Pose2::new(
            pose.x + self.cfg.pose_noise_xy_std * nx,
            pose.y + self.cfg.pose_noise_xy_std * ny,
            pose.yaw + self.cfg.pose_noise_yaw_std * nyaw,
        )
    }
}
