//! The teacher a policy imitates during training (PPO's imitation term,
//! `PpoConfig::bc_coef`): the oracle planner, asked for its command in every state the
//! student visits (DAgger labels), knowing either the whole world or only what the beams
//! have returned so far (in motion, or standing still where each was last returned); or
//! `mpc+shield+fence` or `track-search`, which know only the vehicle's own readings.
//!
//! The student drives; the teacher never acts. After each step the teacher's internal
//! yaw-rate model is advanced with the command that was applied
//! ([`trinav_planners::Oracle::commit`]), so its rollouts start from the vehicle's real
//! turn rate rather than from the rate its own (unused) commands would have produced.

use serde::{Deserialize, Serialize};
use trinav_core::{ConfigError, Planner};
use trinav_planners::{
    Geofence, GeofenceConfig, Mpc, MpcConfig, Oracle, OracleConfig, Rect, SeenSet, Shield, ShieldConfig,
    StillSet, TrackSearch, TrackSearchConfig,
};
use trinav_sim::Sim;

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
    /// The true shape of the obstacles some beam has returned, each standing still where
    /// it was when a beam last returned it (the `oracle-seen-still` planner): what a
    /// memory of returns knows, without any motion, which a student with remembered
    /// ranges can follow.
    SeenStill,
    /// Nothing but the vehicle's own readings: the MPC planner behind the shield and the
    /// geofence (the `mpc+shield+fence` method, default settings), planning on every step
    /// whether or not a label is asked, so its memory of returns is the one it would keep
    /// flying. A student with the same readings could in principle reproduce all of it.
    Sensing,
    /// Nothing but the vehicle's own readings: the `track-search` planner (the oracle's
    /// search on the discs a particle filter tracks from the readings; settings in
    /// `track_search`), taking in every step's readings, with its yaw-rate model following
    /// the applied commands.
    Tracked,
}

/// The teacher of the imitation term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct TeacherConfig {
    /// What it knows (default `oracle`).
    pub knows: TeacherKnowledge,
    /// The oracle planner's settings (default: the `oracle` method's).
    pub oracle: OracleConfig,
    /// The `tracked` teacher's settings (default: the `track-search` method's; not written
    /// when default).
    #[serde(skip_serializing_if = "is_default_track_search")]
    pub track_search: TrackSearchConfig,
}

fn is_default_track_search(c: &TrackSearchConfig) -> bool {
    *c == TrackSearchConfig::default()
}

impl TeacherConfig {
    /// Validates the oracle's and the track search's settings; errors name
    /// `teacher.oracle.*` and `teacher.track_search.*`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.oracle.validate().map_err(|e| e.within("teacher"))?;
        TrackSearch::new(self.track_search).map(|_| ()).map_err(|e| e.within("teacher.track_search"))
    }
}

/// `mpc+shield+fence`, the `sensing` teacher.
type SensingPlanner = Geofence<Shield<Mpc>>;

/// One environment's teacher: the oracle planner and which obstacles have been seen, or
/// the sensing planner and its command for the current state.
pub struct Teacher {
    knows: TeacherKnowledge,
    track_search: TrackSearchConfig,
    oracle: Oracle,
    seen: SeenSet,
    still: StillSet,
    sensing: Option<(SensingPlanner, f64)>,
    tracked: Option<(TrackSearch, f64)>,
}

impl std::fmt::Debug for Teacher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Teacher").field("knows", &self.knows).field("seen", &self.seen_count()).finish()
    }
}

impl Teacher {
    /// A teacher with a validated configuration.
    pub fn new(cfg: &TeacherConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let oracle = Oracle::new(cfg.oracle).map_err(|e| e.within("teacher"))?;
        Ok(Self {
            knows: cfg.knows,
            track_search: cfg.track_search,
            oracle,
            seen: SeenSet::default(),
            still: StillSet::default(),
            sensing: None,
            tracked: None,
        })
    }

    /// Starts an episode in `sim` (after its reset).
    pub fn reset(&mut self, sim: &Sim) {
        self.oracle.reset();
        self.seen.clear();
        self.still.clear();
        self.mark_returns(sim);
        if self.knows == TeacherKnowledge::Sensing {
            let w = &sim.scenario().workspace;
            let ws = Rect { x_min: w.x_min, x_max: w.x_max, y_min: w.y_min, y_max: w.y_max };
            // Default settings on a generated training world: valid by construction (the
            // smallest room, 1.5 m, leaves room inside the fence's 0.15 m margin).
            let mpc = Mpc::new(MpcConfig::default()).expect("default MPC settings are valid");
            let shield =
                Shield::new(ShieldConfig::default(), mpc).expect("default shield settings are valid");
            let planner = Geofence::new(GeofenceConfig::default(), ws, shield)
                .expect("a training workspace leaves room inside the geofence");
            self.sensing = Some((planner, 0.0));
            self.plan(sim);
        }
        if self.knows == TeacherKnowledge::Tracked {
            let cfg = self.track_search;
            let (planner, _) = self.tracked.get_or_insert_with(|| {
                (TrackSearch::new(cfg).expect("validated with the teacher's settings"), 0.0)
            });
            planner.reset();
            self.plan(sim);
        }
    }

    /// Records the command `cmd` (rad/s, within bounds) that `sim` has just applied for
    /// one step, and what its beams returned after it.
    pub fn after_step(&mut self, cmd: f64, sim: &Sim) {
        self.oracle.commit(cmd, sim.scenario().vehicle.dt);
        if let Some((p, _)) = &mut self.tracked {
            p.commit(cmd, sim.scenario().vehicle.dt);
        }
        self.mark_returns(sim);
        if sim.termination().is_none() {
            self.plan(sim);
        }
    }

    /// Takes in which obstacles `sim`'s readings returned from (and, for `seen-still`,
    /// where they are now).
    fn mark_returns(&mut self, sim: &Sim) {
        self.seen.mark(sim.range_sources());
        if self.knows == TeacherKnowledge::SeenStill {
            self.still.mark(sim.world(), sim.time(), sim.range_sources());
        }
    }

    /// The sensing or tracking planner's command for `sim`'s current state, kept for the
    /// label.
    fn plan(&mut self, sim: &Sim) {
        if self.sensing.is_none() && self.tracked.is_none() {
            return;
        }
        let mut input = sim.planner_input();
        input.oracle = None;
        if let Some((p, cmd)) = &mut self.sensing {
            *cmd = p.plan(&input);
        }
        if let Some((p, cmd)) = &mut self.tracked {
            *cmd = p.choose(&input);
        }
    }

    /// The teacher's command (rad/s) in `sim`'s current state; its own state is unchanged.
    pub fn action(&mut self, sim: &Sim) -> f64 {
        let label = self.sensing.as_ref().map(|(_, c)| *c).or(self.tracked.as_ref().map(|(_, c)| *c));
        if let Some(cmd) = label {
            return cmd;
        }
        let mut input = sim.planner_input();
        let seen = self.seen.view(sim.world());
        match self.knows {
            TeacherKnowledge::Seen => input.oracle = Some(&seen),
            TeacherKnowledge::SeenStill => input.oracle = Some(&self.still),
            _ => {}
        }
        self.oracle.choose(&input)
    }

    /// How many obstacles the beams have returned this episode.
    pub fn seen_count(&self) -> usize {
        self.seen.count()
    }
}
