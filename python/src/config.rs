//! Presets, suites and overrides: the names Python may pass, checked against what the Rust
//! side knows, and nested overrides merged into a preset's `NavEnvConfig` / `PpoConfig`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde::{de::DeserializeOwned, Serialize};
use serde_json::Value;
use trinav_nav::presets::{preset, Preset, PRESET_NAMES};
use trinav_nav::NavEnvConfig;
use trinav_nav::WorldDistribution;
use trinav_ppo::PpoConfig;
use trinav_sim::{Level, Suite, SuiteSize};

/// Suite generators by name (`trinav_sim::Suite::ALL`): `paper`, fitted to the paper's path
/// lengths and clearances, `paper-v1`, its first fit, `dense`, the rules before any fit,
/// and the world families (docs/families.md).
pub const SUITES: [&str; 8] = ["paper", "paper-v1", "dense", "forest", "walls", "arena", "traffic", "mixed"];

/// A suite by name; other names are refused with the known ones.
pub fn check_suite(suite: &str) -> PyResult<Suite> {
    suite.parse::<Suite>().map_err(|_| {
        PyValueError::new_err(format!("unknown suite `{suite}`; known suites: {}", SUITES.join(", ")))
    })
}

/// A navigation preset by name.
pub fn nav_preset(name: &str) -> PyResult<Preset> {
    preset(name).ok_or_else(|| {
        PyValueError::new_err(format!("unknown preset `{name}`; known presets: {}", PRESET_NAMES.join(", ")))
    })
}

/// A suite size from 5 or 20.
pub fn suite_size(size: u32) -> PyResult<SuiteSize> {
    SuiteSize::try_from(size).map_err(|e| PyValueError::new_err(format!("size: {e}")))
}

/// A congestion level by name.
pub fn level(name: &str) -> PyResult<Level> {
    name.parse().map_err(|e: String| PyValueError::new_err(format!("level: {e}")))
}

/// Merges `over` into `base` recursively. Every key of `over` must exist in `base` (a typo
/// is an error naming the key and the fields that exist), except below a value that is
/// null in `base` (an unset optional section, replaced whole).
fn merge(base: &mut Value, over: &Value, path: &str) -> PyResult<()> {
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                let sub = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                match b.get_mut(k) {
                    Some(slot) if slot.is_null() => *slot = v.clone(),
                    Some(slot) => merge(slot, v, &sub)?,
                    None => {
                        let known: Vec<&str> = b.keys().map(|s| s.as_str()).collect();
                        return Err(PyValueError::new_err(format!(
                            "unknown field `{sub}`; the fields here are: {}",
                            known.join(", ")
                        )));
                    }
                }
            }
            Ok(())
        }
        (slot, v) => {
            *slot = v.clone();
            Ok(())
        }
    }
}

/// `base` with the nested overrides `over` (a JSON object) applied, parsed back.
pub fn with_overrides<T: Serialize + DeserializeOwned>(
    base: &T,
    over: Option<&Value>,
    what: &str,
) -> PyResult<T> {
    let Some(over) = over else {
        return serde_json::from_value(serde_json::to_value(base).map_err(crate::value_err)?)
            .map_err(crate::value_err);
    };
    if !over.is_object() {
        return Err(PyValueError::new_err(format!("{what}: expected a dict of fields")));
    }
    let mut v = serde_json::to_value(base).map_err(crate::value_err)?;
    merge(&mut v, over, "").map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
    serde_json::from_value(v).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// The environment of `preset_name` with its suite worlds drawn from `suite` (a preset
/// whose worlds are not suite cells, such as the lab rooms, keeps them), then the
/// overrides, validated.
pub fn env_config(preset_name: &str, suite: &str, over: Option<&Value>) -> PyResult<(Preset, NavEnvConfig)> {
    let suite = check_suite(suite)?;
    let p = nav_preset(preset_name)?;
    let mut base = p.env.clone();
    if let WorldDistribution::Suite { suite: s, .. } = &mut base.world {
        *s = suite;
    }
    let env: NavEnvConfig = with_overrides(&base, over, "env_overrides")?;
    env.validate().map_err(|e| PyValueError::new_err(format!("env_overrides: {e}")))?;
    Ok((p, env))
}

/// The PPO settings of a preset with overrides, validated.
pub fn ppo_config(p: &Preset, over: Option<&Value>) -> PyResult<PpoConfig> {
    let cfg: PpoConfig = with_overrides(&p.ppo, over, "ppo_overrides")?;
    cfg.validate().map_err(|e| PyValueError::new_err(format!("ppo_overrides: {e}")))?;
    Ok(cfg)
}
