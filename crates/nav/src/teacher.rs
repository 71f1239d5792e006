//! The teacher a policy imitates during training (PPO's imitation term,
//! `PpoConfig::bc_coef`): the oracle planner, asked for its command in every state the
//! student visits (DAgger labels), knowing either the whole world or only what the beams
//! have returned so far.
//!
//! The student drives; the teacher never acts. After each step the teacher's internal
//! yaw-rate model is advanced with the command that was applied
//! ([`trinav_planners::Oracle::commit`]), so its rollouts start from the vehicle's real
//! turn rate rather than from the rate its own (unused) commands would have produced.

use serde::{Deserialize, Serialize};
use trinav_core::{ConfigError, Planner, Shape, WorldOracle};
use trinav_planners::{Oracle, OracleConfig};
use trinav_sim::{Sim, World};

/// What the teacher knows of the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TeacherKnowledge {
    /// Every obstacle's true shape and motion, seen or not (the `oracle` planner).
    #[default]
    Oracle,
    /// The true shape and motion of the obstacles some beam has returned during this
    /// episode, and nothing of the others: the decisions a student could in principle
    /// reproduce from its own readings.
    Seen,
}

/// The teacher of the imitation term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct TeacherConfig {
    /// What it knows (default `oracle`).
    pub knows: TeacherKnowledge,
    /// The oracle planner's settings (default: the `oracle` method's).
    pub oracle: OracleConfig,
}

impl TeacherConfig {
    /// Validates the oracle's settings; errors name `teacher.oracle.*`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.oracle.validate().map_err(|e| e.within("teacher"))
    }
}

/// One environment's teacher: the oracle planner and which obstacles have been seen.
#[derive(Debug, Clone)]
pub struct Teacher {
    knows: TeacherKnowledge,
    oracle: Oracle,
    seen: Vec<bool>,
}

/// The world as the `seen` teacher knows it.
struct SeenWorld<'a> {
    world: &'a World,
    seen: &'a [bool],
}

impl WorldOracle for SeenWorld<'_> {
    fn shapes_at(&self, t: f64, out: &mut Vec<Shape>) {
        out.extend(self.seen.iter().enumerate().filter(|(_, s)| **s).map(|(i, _)| self.world.shape_at(i, t)));
    }
}

impl Teacher {
    /// A teacher with a validated configuration.
    pub fn new(cfg: &TeacherConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let oracle = Oracle::new(cfg.oracle).map_err(|e| e.within("teacher"))?;
        Ok(Self { knows: cfg.knows, oracle, seen: Vec::new() })
    }

    /// Starts an episode in `sim` (after its reset).
    pub fn reset(&mut self, sim: &Sim) {
        self.oracle.reset();
        self.seen.clear();
        self.seen.resize(sim.world().len(), false);
        self.mark(sim);
    }

    /// Records the command `cmd` (rad/s, within bounds) that `sim` has just applied for
    /// one step, and what its beams returned after it.
    pub fn after_step(&mut self, cmd: f64, sim: &Sim) {
        self.oracle.commit(cmd, sim.scenario().vehicle.dt);
        self.mark(sim);
    }

    fn mark(&mut self, sim: &Sim) {
        for &i in sim.range_sources().iter().flatten() {
            self.seen[i] = true;
        }
    }

    /// The teacher's command (rad/s) in `sim`'s current state; its own state is unchanged.
    pub fn action(&mut self, sim: &Sim) -> f64 {
        let mut input = sim.planner_input();
        let seen = SeenWorld { world: sim.world(), seen: &self.seen };
        if self.knows == TeacherKnowledge::Seen {
            input.oracle = Some(&seen);
        }
        self.oracle.choose(&input)
    }

    /// How many obstacles the beams have returned this episode.
    pub fn seen_count(&self) -> usize {
        self.seen.iter().filter(|s| **s).count()
    }
}
