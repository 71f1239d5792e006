//! A planner factory for the reproduction: the registry's methods plus aliases that name a
//! checkpoint directory and an optional execution-time S-shape configuration (ablation
//! variants, S-shape settings), so CSV method names stay short and path-free.

use crate::registry::Registry;
use crate::runner::{PlannerFactory, Sources};
use anyhow::Result;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use trinav_core::Planner;
use trinav_nav::LearnedPlanner;
use trinav_planners::{SShape, SShapeConfig};
use trinav_sim::Scenario;

/// A named learned planner: checkpoint directory and execution-time S-shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Alias {
    /// Checkpoint directory (model.safetensors + model.json).
    pub checkpoint: PathBuf,
    /// S-shape wrapper applied at execution, if any.
    pub sshape: Option<SShapeConfig>,
}

/// Registry methods plus aliases.
pub struct ReproFactory<'a> {
    registry: &'a Registry,
    aliases: HashMap<String, Alias>,
}

impl<'a> ReproFactory<'a> {
    /// A factory delegating unknown names to `registry`.
    pub fn new(registry: &'a Registry) -> Self {
        Self { registry, aliases: HashMap::new() }
    }

    /// Adds (or replaces) an alias.
    pub fn alias(&mut self, name: &str, alias: Alias) {
        self.aliases.insert(name.to_string(), alias);
    }

    /// A learned planner from a checkpoint (the registry loads and caches it).
    pub fn learned(&self, checkpoint: &Path, name: &str, scenario: &Scenario) -> Result<LearnedPlanner> {
        self.registry.learned(checkpoint, name, scenario)
    }
}

pub use crate::registry::learned_planner;

impl PlannerFactory for ReproFactory<'_> {
    fn make(&self, method: &str, scenario: &Scenario) -> Result<Box<dyn Planner>> {
        match self.aliases.get(method) {
            Some(a) => {
                let lp = self.learned(&a.checkpoint, method, scenario)?;
                Ok(match a.sshape {
                    Some(s) => Box::new(SShape::new(s, lp)?),
                    None => Box::new(lp),
                })
            }
            None => self.registry.make(method, scenario),
        }
    }

    fn sources(&self, method: &str) -> Result<Sources> {
        match self.aliases.get(method) {
            Some(a) => {
                let mut out = Sources::new();
                crate::registry::checkpoint_sources(&a.checkpoint, &mut out)?;
                if let Some(s) = &a.sshape {
                    out.insert("sshape".into(), serde_json::to_string(s)?);
                }
                Ok(out)
            }
            None => self.registry.sources(method),
        }
    }
}
