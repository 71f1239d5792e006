//! The oracle that knows only what the beams have shown: the [`Oracle`]'s search over the
//! true shape and motion of every obstacle some beam has returned during this episode, and
//! nothing of the others.
//!
//! It bounds what a planner could do with perfect use of its own readings: once a beam has
//! touched an obstacle it knows the whole of it (a wall's full length, a mover's path for
//! the rest of the episode), which is more than any sensing planner can infer, but it
//! cannot avoid what no beam has returned. Where it fails, the three beams did not show
//! enough in time; where the oracle succeeds and it does not, the difference is what the
//! beams never showed.

use trinav_core::{ConfigError, Planner, PlannerInput, Shape, WorldOracle};

use crate::{Oracle, OracleConfig};

/// Which obstacles (by index in [`WorldOracle::shapes_at`] order) the beams have returned.
#[derive(Debug, Clone, Default)]
pub struct SeenSet {
    seen: Vec<bool>,
}

impl SeenSet {
    /// Forgets every obstacle (a new episode).
    pub fn clear(&mut self) {
        self.seen.clear();
    }

    /// Adds the obstacles that the readings' `sources` (one per reading, `None` for no
    /// return) came from.
    pub fn mark(&mut self, sources: &[Option<usize>]) {
        for &i in sources.iter().flatten() {
            if i >= self.seen.len() {
                self.seen.resize(i + 1, false);
            }
            self.seen[i] = true;
        }
    }

    /// How many obstacles have been returned.
    pub fn count(&self) -> usize {
        self.seen.iter().filter(|s| **s).count()
    }

    /// `world` reduced to the obstacles returned so far.
    pub fn view<'a>(&'a self, world: &'a dyn WorldOracle) -> SeenView<'a> {
        SeenView { world, seen: &self.seen }
    }
}

/// A world that shows only the obstacles of a [`SeenSet`].
pub struct SeenView<'a> {
    world: &'a dyn WorldOracle,
    seen: &'a [bool],
}

impl WorldOracle for SeenView<'_> {
    fn shapes_at(&self, t: f64, out: &mut Vec<Shape>) {
        let start = out.len();
        self.world.shapes_at(t, out);
        let mut keep = start;
        for i in start..out.len() {
            if self.seen.get(i - start).copied().unwrap_or(false) {
                out.swap(keep, i);
                keep += 1;
            }
        }
        out.truncate(keep);
    }
}

/// Every returned obstacle as it was when a beam last returned it, standing still: what a
/// perfect memory of returns knows without knowing any motion.
#[derive(Debug, Clone, Default)]
pub struct StillSet {
    shapes: Vec<Option<Shape>>,
    scratch: Vec<Shape>,
}

impl StillSet {
    /// Forgets every obstacle (a new episode).
    pub fn clear(&mut self) {
        self.shapes.clear();
    }

    /// Records, for each obstacle the readings' `sources` came from, its true shape at
    /// time `t` in `world`.
    pub fn mark(&mut self, world: &dyn WorldOracle, t: f64, sources: &[Option<usize>]) {
        if sources.iter().all(Option::is_none) {
            return;
        }
        self.scratch.clear();
        world.shapes_at(t, &mut self.scratch);
        for &i in sources.iter().flatten() {
            if i >= self.shapes.len() {
                self.shapes.resize(i + 1, None);
            }
            self.shapes[i] = self.scratch.get(i).copied();
        }
    }
}

impl WorldOracle for StillSet {
    fn shapes_at(&self, _t: f64, out: &mut Vec<Shape>) {
        out.extend(self.shapes.iter().flatten().copied());
    }
}

/// The `oracle-seen` planner: the [`Oracle`] on the obstacles its beams have returned;
/// [`OracleSeen::still`] (`oracle-seen-still`) knows each of them only where it was when
/// last returned, not moving.
///
/// It reads which obstacle each reading came from through
/// [`WorldOracle::range_sources`]; given a world that does not tell (or none), it knows no
/// obstacle and flies the oracle's search on an empty world.
#[derive(Debug)]
pub struct OracleSeen {
    oracle: Oracle,
    seen: SeenSet,
    still: Option<StillSet>,
}

impl OracleSeen {
    /// Validates `cfg` (the [`Oracle`]'s settings).
    pub fn new(cfg: OracleConfig) -> Result<Self, ConfigError> {
        Ok(Self { oracle: Oracle::new(cfg)?, seen: SeenSet::default(), still: None })
    }

    /// The same search on every returned obstacle frozen where a beam last returned it:
    /// the difference to [`OracleSeen::new`] is what knowing the returned obstacles'
    /// motion is worth.
    pub fn still(cfg: OracleConfig) -> Result<Self, ConfigError> {
        Ok(Self { still: Some(StillSet::default()), ..Self::new(cfg)? })
    }

    /// How many obstacles the beams have returned this episode.
    pub fn seen_count(&self) -> usize {
        self.seen.count()
    }
}

impl Planner for OracleSeen {
    fn name(&self) -> String {
        if self.still.is_some() { "oracle-seen-still" } else { "oracle-seen" }.into()
    }

    fn reset(&mut self) {
        self.oracle.reset();
        self.seen.clear();
        if let Some(s) = &mut self.still {
            s.clear();
        }
    }

    fn plan(&mut self, input: &PlannerInput<'_>) -> f64 {
        let Some(world) = input.oracle else {
            return self.oracle.plan(input);
        };
        if let Some(sources) = world.range_sources() {
            self.seen.mark(sources);
            if let Some(still) = &mut self.still {
                still.mark(world, input.t, sources);
            }
        }
        let view = self.seen.view(world);
        let mut known = *input;
        known.oracle = Some(match &self.still {
            Some(still) => still,
            None => &view,
        });
        self.oracle.plan(&known)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::input;
    use trinav_core::{Beam, Circle, Pose2, RangeReading, Vec2};

    /// Two cylinders: one on the line to the target at (2, 0), one far off it; the
    /// readings say which of them (if any) a beam returned from.
    struct World {
        sources: Vec<Option<usize>>,
    }

    impl WorldOracle for World {
        fn shapes_at(&self, _t: f64, out: &mut Vec<Shape>) {
            out.push(Shape::Circle(Circle { c: Vec2::new(8.0, 8.0), r: 0.2 }));
            out.push(Shape::Circle(Circle { c: Vec2::new(1.0, 0.0), r: 0.2 }));
        }

        fn range_sources(&self) -> Option<&[Option<usize>]> {
            Some(&self.sources)
        }
    }

    fn command(p: &mut dyn Planner, world: &dyn WorldOracle) -> f64 {
        let beams = [Beam { angle: 0.0, mount_x: 0.0, mount_y: 0.0 }];
        let ranges: [RangeReading; 1] = [None];
        let mut i = input(0.0, Pose2::new(0.0, 0.0, 0.0), &ranges, &beams);
        i.oracle = Some(world);
        p.plan(&i)
    }

    #[test]
    fn it_avoids_only_what_a_beam_has_returned_and_remembers_it() {
        let mut p = OracleSeen::new(OracleConfig::default()).unwrap();
        let unseen = World { sources: vec![None] };
        let blocker = World { sources: vec![Some(1)] };
        let mut oracle = Oracle::new(OracleConfig::default()).unwrap();
        let full = command(&mut oracle, &blocker);
        assert!(full.abs() > 0.1, "the oracle turns at the cylinder on the line: {full}");

        assert!(command(&mut p, &unseen).abs() < 1e-9, "nothing returned, straight at the target");
        assert_eq!(p.seen_count(), 0);
        p.reset();
        assert_eq!(command(&mut p, &blocker), full, "returned: the oracle's command");
        assert_eq!(p.seen_count(), 1);
        p.reset();
        oracle.reset();
        command(&mut p, &blocker);
        let later = command(&mut p, &unseen);
        command(&mut oracle, &blocker);
        assert_eq!(later, command(&mut oracle, &blocker), "a returned obstacle stays known");
        p.reset();
        assert_eq!(p.seen_count(), 0, "a new episode forgets");
    }

    /// A cylinder moving along +y at 1 m/s from (1, -1): at t it is at (1, t - 1).
    struct Mover {
        sources: Vec<Option<usize>>,
    }

    impl WorldOracle for Mover {
        fn shapes_at(&self, t: f64, out: &mut Vec<Shape>) {
            out.push(Shape::Circle(Circle { c: Vec2::new(1.0, t - 1.0), r: 0.2 }));
        }

        fn range_sources(&self) -> Option<&[Option<usize>]> {
            Some(&self.sources)
        }
    }

    #[test]
    fn the_still_variant_knows_a_returned_mover_where_it_was_not_where_it_goes() {
        let mut still = OracleSeen::still(OracleConfig::default()).unwrap();
        assert_eq!(still.name(), "oracle-seen-still");
        let w = Mover { sources: vec![Some(0)] };
        command(&mut still, &w);
        assert_eq!(still.seen_count(), 1);
        let s = still.still.as_ref().unwrap();
        let mut out = Vec::new();
        s.shapes_at(5.0, &mut out);
        assert_eq!(out.len(), 1);
        assert!(matches!(out[0], Shape::Circle(c) if c.c == Vec2::new(1.0, -1.0)), "frozen at t = 0");
        // Not returned again: the memory keeps the old place; a new episode forgets it.
        let quiet = Mover { sources: vec![None] };
        command(&mut still, &quiet);
        out.clear();
        still.still.as_ref().unwrap().shapes_at(0.0, &mut out);
        assert_eq!(out.len(), 1);
        still.reset();
        out.clear();
        still.still.as_ref().unwrap().shapes_at(0.0, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn the_view_keeps_the_worlds_order_of_the_returned_shapes() {
        let mut s = SeenSet::default();
        s.mark(&[Some(1), None]);
        let w = World { sources: vec![] };
        let mut out = vec![Shape::Circle(Circle { c: Vec2::new(-5.0, 0.0), r: 1.0 })];
        s.view(&w).shapes_at(0.0, &mut out);
        assert_eq!(out.len(), 2, "what was in `out` stays, one returned shape follows");
        assert!(matches!(out[1], Shape::Circle(c) if c.c == Vec2::new(1.0, 0.0)));
    }
}
