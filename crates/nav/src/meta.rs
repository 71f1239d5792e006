//! What a navigation checkpoint records about its environment, and the checks that refuse
//! a checkpoint that does not match the environment it is asked to drive.

use crate::config::NavEnvConfig;
use crate::state::DistanceScale;
use serde::{Deserialize, Serialize};
use trinav_core::Beam;
use trinav_grid::GridConfig;
use trinav_planners::SShapeConfig;

/// Marker of navigation checkpoints.
pub const META_KIND: &str = "trinav-nav/v1";

/// The environment description stored in a checkpoint's sidecar (`env_meta`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvMeta {
    /// Always [`META_KIND`].
    pub kind: String,
    /// Training preset name, if any.
    pub preset: Option<String>,
    /// The state includes the grid map.
    pub use_map: bool,
    /// Grid configuration (with the map).
    pub grid: Option<GridConfig>,
    /// Beams the policy was trained with (body frame).
    pub beams: Vec<Beam>,
    /// Sensor max range (m).
    pub max_range: f64,
    /// Distance scaling of l.
    pub distance_scale: DistanceScale,
    /// S-shape applied inside the environment during training.
    pub sshape_in_training: Option<SShapeConfig>,
    /// State length.
    pub obs_len: usize,
    /// Psi in the state is signed (e / pi) rather than |e| / pi (absent in older
    /// checkpoints: false).
    #[serde(default)]
    pub signed_bearing: bool,
    /// With the map, the ranges at t and t-1 follow the 68 inputs (absent in older
    /// checkpoints: false).
    #[serde(default)]
    pub map_with_ranges: bool,
    /// Steps of range history before t-1 in the state (absent in older checkpoints: 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub range_history: usize,
    /// The last command / r_max is the state's last input (absent in older checkpoints:
    /// false).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub previous_command: bool,
    /// Remembered ranges are the state's last inputs (absent in older checkpoints: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub memory_ranges: Option<crate::state::MemoryRanges>,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

/// A checkpoint that does not fit the environment.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetaError {
    /// The sidecar has no navigation description or it does not parse.
    #[error("checkpoint is not a trinav navigation policy: {0}")]
    NotNav(String),
    /// A field disagrees with what the environment needs.
    #[error("checkpoint does not match the environment: `{field}` is {found} in the checkpoint but {expected} here")]
    Mismatch {
        /// The differing field.
        field: String,
        /// Checkpoint value.
        found: String,
        /// Environment value.
        expected: String,
    },
}

impl EnvMeta {
    /// The description of an environment configuration with its beams.
    pub fn of(
        cfg: &NavEnvConfig,
        preset: Option<&str>,
        beams: &[Beam],
        max_range: f64,
        obs_len: usize,
    ) -> Self {
        Self {
            kind: META_KIND.into(),
            preset: preset.map(str::to_string),
            use_map: cfg.use_map,
            grid: cfg.use_map.then(|| cfg.grid.clone()),
            beams: beams.to_vec(),
            max_range,
            distance_scale: cfg.distance_scale,
            sshape_in_training: cfg.sshape,
            obs_len,
            signed_bearing: cfg.signed_bearing,
            map_with_ranges: cfg.use_map && cfg.map_with_ranges,
            range_history: cfg.range_history,
            previous_command: cfg.previous_command,
            memory_ranges: cfg.memory_ranges,
        }
    }

    /// Parses the sidecar's `env_meta` value.
    pub fn from_json(v: &serde_json::Value) -> Result<Self, MetaError> {
        let m: EnvMeta = serde_json::from_value(v.clone()).map_err(|e| MetaError::NotNav(e.to_string()))?;
        if m.kind != META_KIND {
            return Err(MetaError::NotNav(format!("kind `{}`, expected `{META_KIND}`", m.kind)));
        }
        Ok(m)
    }

    /// As JSON for the sidecar.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("EnvMeta serialises")
    }

    /// Checks that this checkpoint can drive a vehicle with `beams` and `max_range`, and,
    /// when `grid` is given, that the grid configuration is the one trained with.
    pub fn check(&self, beams: &[Beam], max_range: f64, grid: Option<&GridConfig>) -> Result<(), MetaError> {
        let mismatch = |field: &str, found: String, expected: String| {
            Err(MetaError::Mismatch { field: field.into(), found, expected })
        };
        if self.beams.len() != beams.len() {
            return mismatch("sensors.beams (count)", self.beams.len().to_string(), beams.len().to_string());
        }
        for (i, (a, b)) in self.beams.iter().zip(beams).enumerate() {
            if (a.angle - b.angle).abs() > 1e-9 {
                return mismatch(
                    &format!("sensors.beams[{i}].angle"),
                    a.angle.to_string(),
                    b.angle.to_string(),
                );
            }
        }
        if (self.max_range - max_range).abs() > 1e-9 {
            return mismatch("sensors.max_range", self.max_range.to_string(), max_range.to_string());
        }
        if let Some(g) = grid {
            match &self.grid {
                None => {
                    return mismatch(
                        "use_map",
                        "false".into(),
                        "true (a grid configuration was given)".into(),
                    )
                }
                Some(mine) if mine != g => {
                    return mismatch("grid", format!("{mine:?}"), format!("{g:?}"));
                }
                _ => {}
            }
        }
        Ok(())
    }
}
