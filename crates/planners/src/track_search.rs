//! The `track-search` planner: the [`Oracle`]'s search over the obstacles a [`Tracker`]
//! infers from the range readings, each predicted at its estimated velocity.
//!
//! It reads nothing but the readings, the pose and the target, so it flies wherever the
//! other sensing planners do. Against `oracle-seen-still` (the same search on every
//! returned obstacle's true shape, frozen where it was last returned) and `oracle-seen`
//! (the same, moving as it truly does) it measures how much of the movers' motion three
//! beams let a tracker recover.

use serde::{Deserialize, Serialize};
use trinav_core::{error::check_range, Circle, ConfigError, Planner, PlannerInput, Shape, WorldOracle};

use crate::{
    tracker::{TrackedDisc, TrackedWorld, Tracker, TrackerConfig},
    HitMemory, HitMemoryConfig, Oracle, OracleConfig,
};

/// Configuration of [`TrackSearch`]: the search's and the tracker's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackSearchConfig {
    /// The search over candidate yaw-rate sequences (the oracle's, default settings).
    pub search: OracleConfig,
    /// The tracker.
    pub tracker: TrackerConfig,
    /// Recent returns also avoided as they are, standing points (default: those of the
    /// last 3 s, at most 256): a wall is a line of returns no disc explains.
    pub points: HitMemoryConfig,
    /// Radius of each such point for the search (m, default 0.02). Range `[0, 1]`.
    pub point_radius_m: f64,
}

impl Default for TrackSearchConfig {
    fn default() -> Self {
        Self {
            search: OracleConfig::default(),
            tracker: TrackerConfig::default(),
            points: HitMemoryConfig { duration_s: 3.0, max_points: 256, ..HitMemoryConfig::default() },
            point_radius_m: 0.02,
        }
    }
}

/// The oracle's search on tracked discs.
#[derive(Debug, Clone)]
pub struct TrackSearch {
    oracle: Oracle,
    tracker: Tracker,
    discs: Vec<TrackedDisc>,
    points: HitMemory,
    point_radius_m: f64,
}

impl TrackSearch {
    /// Validates `cfg`; errors name the field as the file writes it (`search.samples`,
    /// `tracker.gate_m`).
    pub fn new(cfg: TrackSearchConfig) -> Result<Self, ConfigError> {
        let oracle = Oracle::new(cfg.search).map_err(|e| ConfigError {
            field: e.field.strip_prefix("oracle.").map_or(e.field.clone(), |f| format!("search.{f}")),
            ..e
        })?;
        check_range("point_radius_m", cfg.point_radius_m, 0.0, 1.0)?;
        cfg.points.validate("points")?;
        Ok(Self {
            oracle,
            tracker: Tracker::new(cfg.tracker)?,
            discs: Vec::new(),
            points: HitMemory::new(cfg.points)?,
            point_radius_m: cfg.point_radius_m,
        })
    }

    /// Takes in the step's readings and returns the command the search gives now, without
    /// recording it as applied: a teacher labelling the states another controller drives
    /// calls this, then [`TrackSearch::commit`] with the command that was applied.
    pub fn choose(&mut self, input: &PlannerInput<'_>) -> f64 {
        self.tracker.update(input.t, input.pose, input.beams, input.ranges, input.max_range);
        self.discs.clear();
        self.tracker.discs(&mut self.discs);
        // With no duration the memory stays empty (it would otherwise hold this step's
        // returns), so the search sees the discs alone.
        if self.points.config().duration_s > 0.0 {
            self.points.update(input);
        }
        let world = WithPoints {
            tracked: TrackedWorld { discs: &self.discs, t0: input.t },
            points: &self.points,
            radius: self.point_radius_m,
        };
        let mut known = *input;
        known.oracle = Some(&world);
        self.oracle.choose(&known)
    }

    /// Records `cmd` (rad/s, already clipped) as applied for the next `dt` seconds.
    pub fn commit(&mut self, cmd: f64, dt: f64) {
        self.oracle.commit(cmd, dt);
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
        self.points.clear();
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        let cmd = self.choose(input);
        self.commit(cmd, input.dt);
        cmd
    }
}

/// The tracked discs and the remembered returns, as standing points.
struct WithPoints<'a> {
    tracked: TrackedWorld<'a>,
    points: &'a HitMemory,
    radius: f64,
}

impl WorldOracle for WithPoints<'_> {
    fn shapes_at(&self, t: f64, out: &mut Vec<Shape>) {
        self.tracked.shapes_at(t, out);
        out.extend(self.points.points().iter().map(|h| Shape::Circle(Circle { c: h.p, r: self.radius })));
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
