//! The `track-search` planner: the [`Oracle`]'s search over the obstacles a [`Tracker`]
//! infers from the range readings, each predicted at its estimated velocity.
//!
//! It reads nothing but the readings, the pose and the target, so it flies wherever the
//! other sensing planners do. Against `oracle-seen-still` (the same search on every
//! returned obstacle's true shape, frozen where it was last returned) and `oracle-seen`
//! (the same, moving as it truly does) it measures how much of the movers' motion three
//! beams let a tracker recover.

use serde::{Deserialize, Serialize};
use trinav_core::{ConfigError, Planner, PlannerInput};

use crate::{
    tracker::{TrackedDisc, TrackedWorld, Tracker, TrackerConfig},
    Oracle, OracleConfig,
};

/// Configuration of [`TrackSearch`]: the search's and the tracker's settings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackSearchConfig {
    /// The search over candidate yaw-rate sequences (the oracle's, default settings).
    pub search: OracleConfig,
    /// The tracker.
    pub tracker: TrackerConfig,
}

/// The oracle's search on tracked discs.
#[derive(Debug, Clone)]
pub struct TrackSearch {
    oracle: Oracle,
    tracker: Tracker,
    discs: Vec<TrackedDisc>,
}

impl TrackSearch {
    /// Validates `cfg`; errors name the field as the file writes it (`search.samples`,
    /// `tracker.gate_m`).
    pub fn new(cfg: TrackSearchConfig) -> Result<Self, ConfigError> {
        let oracle = Oracle::new(cfg.search).map_err(|e| ConfigError {
            field: e.field.strip_prefix("oracle.").map_or(e.field.clone(), |f| format!("search.{f}")),
            ..e
        })?;
        Ok(Self { oracle, tracker: Tracker::new(cfg.tracker)?, discs: Vec::new() })
    }

    /// The tracker (its tracks after the last step).
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// The discs the last step's search avoided.
    pub fn discs(&self) -> &[TrackedDisc] {
        &self.discs
    }
}

impl Planner for TrackSearch {
    fn name(&self) -> String {
        "track-search".into()
    }

    fn reset(&mut self) {
        self.oracle.reset();
        self.tracker.clear();
        self.discs.clear();
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        let cmd = self.choose(input);
        self.commit(cmd, input.dt);
        cmd
    }
}

impl TrackSearch {
    /// Takes in the step's readings and returns the command the search gives now, without
    /// recording it as applied: a teacher labelling the states another controller drives
    /// calls this, then [`TrackSearch::commit`] with the command that was applied.
    pub fn choose(&mut self, input: &PlannerInput<'_>) -> f64 {
        self.tracker.update(input.t, input.pose, input.beams, input.ranges, input.max_range);
        self.discs.clear();
        self.tracker.discs(&mut self.discs);
        let world = TrackedWorld { discs: &self.discs, t0: input.t };
        let mut known = *input;
        known.oracle = Some(&world);
        self.oracle.choose(&known)
    }

    /// Records `cmd` (rad/s, already clipped) as applied for the next `dt` seconds.
    pub fn commit(&mut self, cmd: f64, dt: f64) {
        self.oracle.commit(cmd, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::input;
    use trinav_core::{Beam, Pose2};

    #[test]
    fn it_turns_from_a_return_ahead_and_holds_with_nothing_seen() {
        let beams = Beam::default_three();
        let mut p = TrackSearch::new(TrackSearchConfig::default()).unwrap();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        assert!(p.plan(&input(0.0, pose, &[None, None, None], &beams)).abs() < 0.1);
        p.reset();
        let r = p.plan(&input(0.0, pose, &[Some(0.4), None, None], &beams));
        assert!(r.abs() > 0.5, "a return 0.4 m ahead: {r}");
        assert_eq!(p.tracker().track_count(), 1);
        assert!(!p.discs().is_empty());
        p.reset();
        assert_eq!(p.tracker().track_count(), 0);
        assert_eq!(
            p.plan(&input(0.0, pose, &[Some(0.4), None, None], &beams)),
            r,
            "reset restores the start"
        );
    }

    #[test]
    fn invalid_settings_name_the_field() {
        let mut cfg = TrackSearchConfig::default();
        cfg.tracker.gate_m = -1.0;
        assert_eq!(TrackSearch::new(cfg).unwrap_err().field, "tracker.gate_m");
        let mut cfg = TrackSearchConfig::default();
        cfg.search.samples = 1;
        assert_eq!(TrackSearch::new(cfg).unwrap_err().field, "search.samples");
        let cfg: Result<TrackSearchConfig, _> = toml::from_str("[tracker]\nparticle = 3\n");
        assert!(cfg.unwrap_err().to_string().contains("particle"), "unknown fields are refused");
    }
}
