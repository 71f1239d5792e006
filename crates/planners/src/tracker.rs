//! Obstacles tracked from range returns alone: one particle filter per obstacle over a
//! moving disc (centre, velocity, radius), with what the rays did not return as evidence
//! too.
//!
//! Three beams see an obstacle as one range on one ray at a time, so no single reading
//! tells where a disc's centre is or how it moves. A particle filter keeps every
//! explanation the readings allow and lets later readings (a range that shrinks faster
//! than the vehicle approaches, a ray that passes where a hypothesis would be, another
//! beam's return) rule them out:
//!
//! - A return starts a track unless it lies within `gate_m` of a tracked disc. Its
//!   particles are discs with radius in `[radius_min_m, radius_max_m]` whose surface holds
//!   the hit point and faces the sensor; a share `static_prior` of them stand still, the
//!   others move at up to `speed_max` in any direction.
//! - Every period each particle moves with its velocity; the moving ones' velocities
//!   take a random-walk step (`accel_std`), since movers turn back and swing.
//! - Every ray weighs every particle by the range its disc would give that ray: a return
//!   the track owns must be that range (Gaussian, `range_std_m`); a ray that would have
//!   returned the disc but returned nothing or something farther weighs
//!   `miss_likelihood`; a nearer return (an occluder) says nothing.
//! - A track's existence probability falls when its particles are contradicted (the
//!   obstacle moved away or was never there as imagined) and the track is dropped below
//!   `drop_below`, or when nothing has returned it for `forget_s`.
//!
//! For planning, [`Tracker::discs`] summarises each track by at most five discs with
//! velocities: one for its standing particles and one per quadrant of its moving
//! particles' headings, each that holds at least `min_weight` of the track; a disc's
//! radius grows by the spread of its particles' centres. [`TrackedWorld`] presents them
//! as a [`WorldOracle`] that predicts each at constant velocity, so the oracle's search
//! runs on them unchanged (the `track-search` planner).
//!
//! The filter is seeded (`seed`, restarted by [`Tracker::clear`]): the same readings give
//! the same tracks.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use trinav_core::{
    error::{check_range, ConfigError},
    geometry::ray_circle,
    Beam, Circle, Pose2, RangeReading, Shape, Vec2, WorldOracle,
};

/// Configuration of [`Tracker`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Particles per track (default 512). Range `[8, 4096]`.
    pub particles: usize,
    /// Smallest obstacle radius a particle may have (m, default 0.05). Range `[0.01, 2]`.
    pub radius_min_m: f64,
    /// Largest obstacle radius a particle may have (m, default 0.3). Range
    /// `[radius_min_m, 2]`.
    pub radius_max_m: f64,
    /// Fastest an obstacle may move (m/s, default 0.5). Range `[0, 5]`.
    pub speed_max: f64,
    /// Share of a new track's particles that stand still (default 0.5). Range `[0, 1]`.
    pub static_prior: f64,
    /// Random-walk strength of a moving particle's velocity (m/s^2, default 0.5; the
    /// velocity's change over a period `dt` has standard deviation `accel_std sqrt(dt)`).
    /// Range `[0, 10]`.
    pub accel_std: f64,
    /// Range error a return may have against a particle's predicted range (m, default
    /// 0.05: sensor noise plus the disc model's error). Range `[0.001, 1]`.
    pub range_std_m: f64,
    /// Weight of a particle whose disc a ray would have returned but did not (default
    /// 0.05: dropouts and grazing rays). Range `[0, 1]`.
    pub miss_likelihood: f64,
    /// A return within this distance of a track's discs belongs to that track (m, default
    /// 0.15). Range `[0, 2]`.
    pub gate_m: f64,
    /// A track nothing has returned for this long is dropped (s, default 5). Range
    /// `[0, 600]`.
    pub forget_s: f64,
    /// A track whose existence probability falls below this is dropped (default 0.05).
    /// Range `[0, 1)`.
    pub drop_below: f64,
    /// Most tracks held at once; a return beyond it starts none (default 48). Range
    /// `[1, 1024]`.
    pub max_tracks: usize,
    /// Least share of a track's weight a summary disc must hold (default 0.1). Range
    /// `[0, 1]`.
    pub min_weight: f64,
    /// Least existence probability of a track given to the planner (default 0.3). Range
    /// `[0, 1]`.
    pub min_existence: f64,
    /// Seed of the filter's random numbers (default 0).
    pub seed: u64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            particles: 512,
            radius_min_m: 0.05,
            radius_max_m: 0.3,
            speed_max: 0.5,
            static_prior: 0.5,
            accel_std: 0.5,
            range_std_m: 0.05,
            miss_likelihood: 0.05,
            gate_m: 0.15,
            forget_s: 5.0,
            drop_below: 0.05,
            max_tracks: 48,
            min_weight: 0.1,
            min_existence: 0.3,
            seed: 0,
        }
    }
}

fn check_count(field: &str, v: usize, lo: usize, hi: usize) -> Result<(), ConfigError> {
    if v < lo || v > hi {
        return Err(ConfigError::new(field, format!("{v} is outside the allowed range [{lo}, {hi}]")));
    }
    Ok(())
}

impl TrackerConfig {
    /// Checks every field; `prefix` is the dotted path used in errors (e.g. `tracker`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_count(&f("particles"), self.particles, 8, 4096)?;
        check_range(&f("radius_min_m"), self.radius_min_m, 0.01, 2.0)?;
        check_range(&f("radius_max_m"), self.radius_max_m, self.radius_min_m, 2.0)?;
        check_range(&f("speed_max"), self.speed_max, 0.0, 5.0)?;
        check_range(&f("static_prior"), self.static_prior, 0.0, 1.0)?;
        check_range(&f("accel_std"), self.accel_std, 0.0, 10.0)?;
        check_range(&f("range_std_m"), self.range_std_m, 0.001, 1.0)?;
        check_range(&f("miss_likelihood"), self.miss_likelihood, 0.0, 1.0)?;
        check_range(&f("gate_m"), self.gate_m, 0.0, 2.0)?;
        check_range(&f("forget_s"), self.forget_s, 0.0, 600.0)?;
        check_range(&f("drop_below"), self.drop_below, 0.0, 1.0)?;
        if self.drop_below >= 1.0 {
            return Err(ConfigError::new(f("drop_below"), "1 is outside the allowed range [0, 1)"));
        }
        check_count(&f("max_tracks"), self.max_tracks, 1, 1024)?;
        check_range(&f("min_weight"), self.min_weight, 0.0, 1.0)?;
        check_range(&f("min_existence"), self.min_existence, 0.0, 1.0)
    }
}

/// One hypothesis of a track: a disc and its velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Particle {
    c: Vec2,
    v: Vec2,
    r: f64,
    moving: bool,
    w: f64,
}

/// One tracked obstacle.
#[derive(Debug, Clone)]
struct Track {
    id: u64,
    particles: Vec<Particle>,
    existence: f64,
    last_return_t: f64,
    returns: usize,
}

/// A summary disc of a track, for planning: where it is at [`Tracker::time`], how it
/// moves, and what share of its track it stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedDisc {
    /// The track it summarises (stable over its life).
    pub track: u64,
    /// Centre (world, m).
    pub c: Vec2,
    /// Velocity (world, m/s); zero for the standing hypothesis.
    pub v: Vec2,
    /// Radius including the spread of its particles' centres (m).
    pub r: f64,
    /// Share of the track's particle weight it stands for.
    pub weight: f64,
    /// The track's existence probability.
    pub existence: f64,
}

/// One ray of a step: origin, unit direction, reading and the track that owns its return.
#[derive(Debug, Clone, Copy)]
struct Ray {
    o: Vec2,
    u: Vec2,
    reading: Option<f64>,
    owner: Option<usize>,
}

/// Weighted sums over a set of particles, for a summary disc.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    w: f64,
    c: Vec2,
    v: Vec2,
    r: f64,
    c2: f64,
}

impl Moments {
    fn add(&mut self, p: &Particle) {
        self.w += p.w;
        self.c = self.c + p.c * p.w;
        self.v = self.v + p.v * p.w;
        self.r += p.r * p.w;
        self.c2 += p.w * p.c.norm2();
    }

    fn disc(&self, tr: &Track) -> TrackedDisc {
        let c = Vec2::new(self.c.x / self.w, self.c.y / self.w);
        // The centres' standard deviation over both axes.
        let spread = (self.c2 / self.w - c.norm2()).max(0.0).sqrt();
        TrackedDisc {
            track: tr.id,
            c,
            v: Vec2::new(self.v.x / self.w, self.v.y / self.w),
            r: self.r / self.w + spread,
            weight: self.w,
            existence: tr.existence,
        }
    }
}

/// A standard normal draw per axis, x first.
fn normal2(rng: &mut ChaCha8Rng) -> Vec2 {
    let x: f64 = rng.sample(StandardNormal);
    let y: f64 = rng.sample(StandardNormal);
    Vec2::new(x, y)
}

/// `v` scaled back to `vmax` if faster: the prior bounds the speed of every hypothesis.
fn cap_speed(v: Vec2, vmax: f64) -> Vec2 {
    let s = v.norm();
    if s > vmax {
        v * (vmax / s)
    } else {
        v
    }
}

/// Moving-disc tracks from range readings (see the module docs).
#[derive(Debug, Clone)]
pub struct Tracker {
    cfg: TrackerConfig,
    rng: ChaCha8Rng,
    tracks: Vec<Track>,
    next_id: u64,
    t: f64,
    max_range: f64,
    rays: Vec<Ray>,
    scratch: Vec<Particle>,
    likelihood: Vec<f64>,
}

impl Tracker {
    /// Validates `cfg`; the tracker holds no track.
    pub fn new(cfg: TrackerConfig) -> Result<Self, ConfigError> {
        cfg.validate("tracker")?;
        Ok(Self {
            cfg,
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            tracks: Vec::new(),
            next_id: 0,
            t: f64::NEG_INFINITY,
            max_range: f64::INFINITY,
            rays: Vec::new(),
            scratch: Vec::new(),
            likelihood: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TrackerConfig {
        &self.cfg
    }

    /// Forgets every track and restarts the random numbers (a new episode).
    pub fn clear(&mut self) {
        self.tracks.clear();
        self.next_id = 0;
        self.t = f64::NEG_INFINITY;
        self.rng = ChaCha8Rng::seed_from_u64(self.cfg.seed);
    }

    /// How many tracks are held.
    pub fn track_count(&self) -> usize {
        self.tracks.len()
    }

    /// Time of the last update (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Takes one step's readings `ranges` of `beams` (body frame), measured at time `t`
    /// (s) from `pose`, with sensor range `max_range` (m). A time that goes backwards (a
    /// new episode without [`Tracker::clear`]) clears the tracker first.
    pub fn update(&mut self, t: f64, pose: Pose2, beams: &[Beam], ranges: &[RangeReading], max_range: f64) {
        if t < self.t {
            self.clear();
        }
        if self.t.is_finite() {
            self.predict(t - self.t);
        }
        self.t = t;
        self.max_range = max_range;
        self.cast(pose, beams, ranges);
        for k in 0..self.rays.len() {
            if let Some(d) = self.rays[k].reading {
                let p = self.rays[k].o + self.rays[k].u * d;
                self.rays[k].owner = self.nearest_track(p);
            }
        }
        for j in 0..self.tracks.len() {
            self.weigh(j);
        }
        for k in 0..self.rays.len() {
            let ray = self.rays[k];
            if let (Some(d), None) = (ray.reading, ray.owner) {
                if self.tracks.len() < self.cfg.max_tracks {
                    self.spawn(ray.o + ray.u * d, ray.u, t);
                    self.rays[k].owner = Some(self.tracks.len() - 1);
                    // The new track's particles meet the step's other rays at once.
                    self.weigh(self.tracks.len() - 1);
                }
            }
        }
        let (forget, drop) = (self.cfg.forget_s, self.cfg.drop_below);
        self.tracks.retain(|tr| tr.existence >= drop && t - tr.last_return_t <= forget + 1e-9);
    }

    fn predict(&mut self, dt: f64) {
        let sd = self.cfg.accel_std * dt.max(0.0).sqrt();
        let vmax = self.cfg.speed_max;
        for tr in &mut self.tracks {
            for p in &mut tr.particles {
                p.c = p.c + p.v * dt;
                if p.moving && sd > 0.0 {
                    p.v = cap_speed(p.v + normal2(&mut self.rng) * sd, vmax);
                }
            }
        }
    }

    fn cast(&mut self, pose: Pose2, beams: &[Beam], ranges: &[RangeReading]) {
        self.rays.clear();
        for (beam, &reading) in beams.iter().zip(ranges) {
            let o = pose.body_to_world(beam.body_point(0.0));
            let u = Vec2::from_angle(pose.yaw + beam.angle);
            let reading = reading.filter(|d| d.is_finite() && *d >= 0.0);
            self.rays.push(Ray { o, u, reading, owner: None });
        }
    }

    /// The track whose particles' surfaces pass nearest `p`, if within the gate.
    fn nearest_track(&self, p: Vec2) -> Option<usize> {
        let mut best = (self.cfg.gate_m, None);
        for (j, tr) in self.tracks.iter().enumerate() {
            for q in &tr.particles {
                let d = ((p - q.c).norm() - q.r).abs();
                if d < best.0 {
                    best = (d, Some(j));
                }
            }
        }
        best.1
    }

    /// A particle's weight from every ray of the step, for track `j`.
    fn ray_likelihood(&self, q: &Particle, j: usize) -> f64 {
        let cfg = &self.cfg;
        let mut l = 1.0;
        for ray in &self.rays {
            let own = ray.owner == Some(j);
            let hit = ray_circle(ray.o, ray.u, &Circle { c: q.c, r: q.r }).filter(|e| *e < self.max_range);
            l *= match (hit, ray.reading) {
                (Some(e), Some(d)) => {
                    let z = (d - e) / cfg.range_std_m;
                    if own {
                        (-0.5 * z * z).exp().max(1e-6)
                    } else if z > 3.0 {
                        cfg.miss_likelihood
                    } else {
                        1.0
                    }
                }
                (Some(_), None) => cfg.miss_likelihood,
                (None, Some(_)) if own => 1e-6,
                (None, _) => 1.0,
            };
        }
        l
    }

    fn weigh(&mut self, j: usize) {
        let n = self.tracks[j].particles.len();
        self.likelihood.clear();
        for i in 0..n {
            let q = self.tracks[j].particles[i];
            let l = self.ray_likelihood(&q, j);
            self.likelihood.push(l);
        }
        let owned = self.rays.iter().any(|r| r.owner == Some(j));
        let tr = &mut self.tracks[j];
        let mut mean = 0.0;
        for (p, l) in tr.particles.iter_mut().zip(&self.likelihood) {
            mean += p.w * l;
            p.w *= l;
        }
        // Existence: the data under the track's hypotheses against the data with no such
        // obstacle, which would leave an owned return unexplained.
        let absent = if owned { self.cfg.miss_likelihood } else { 1.0 };
        let e = tr.existence;
        let post = e * mean / (e * mean + (1.0 - e) * absent);
        tr.existence = if post.is_finite() { post.min(0.999) } else { 0.0 };
        if owned {
            tr.last_return_t = self.t;
            tr.returns += 1;
        }
        if mean <= 0.0 || !mean.is_finite() {
            tr.existence = 0.0;
            return;
        }
        let sum: f64 = tr.particles.iter().map(|p| p.w).sum();
        let mut ess_inv = 0.0;
        for p in &mut tr.particles {
            p.w /= sum;
            ess_inv += p.w * p.w;
        }
        if 1.0 / ess_inv < 0.5 * n as f64 {
            self.resample(j);
        }
    }

    /// Systematic resampling, then a small jitter so copies of one particle spread again.
    fn resample(&mut self, j: usize) {
        let n = self.tracks[j].particles.len();
        let u0: f64 = self.rng.random::<f64>() / n as f64;
        self.scratch.clear();
        let parts = &self.tracks[j].particles;
        let mut acc = parts[0].w;
        let mut i = 0;
        for k in 0..n {
            let u = u0 + k as f64 / n as f64;
            while u > acc && i + 1 < n {
                i += 1;
                acc += parts[i].w;
            }
            self.scratch.push(Particle { w: 1.0 / n as f64, ..parts[i] });
        }
        let (rmin, rmax, vmax) = (self.cfg.radius_min_m, self.cfg.radius_max_m, self.cfg.speed_max);
        for p in &mut self.scratch {
            p.c = p.c + normal2(&mut self.rng) * 0.01;
            let jr: f64 = self.rng.sample(StandardNormal);
            p.r = (p.r + 0.005 * jr).clamp(rmin, rmax);
            if p.moving {
                p.v = cap_speed(p.v + normal2(&mut self.rng) * 0.02, vmax);
            }
        }
        std::mem::swap(&mut self.tracks[j].particles, &mut self.scratch);
    }

    fn spawn(&mut self, p: Vec2, u: Vec2, t: f64) {
        let cfg = self.cfg;
        let n = cfg.particles;
        let mut parts = Vec::with_capacity(n);
        let base = u.y.atan2(u.x);
        for _ in 0..n {
            let r = cfg.radius_min_m + (cfg.radius_max_m - cfg.radius_min_m) * self.rng.random::<f64>();
            // The surface at the hit point faces the sensor: the centre lies beyond it,
            // within a right angle of the ray's direction.
            let a = base + (self.rng.random::<f64>() - 0.5) * std::f64::consts::PI * 0.98;
            let c = p + Vec2::from_angle(a) * r;
            let moving = cfg.speed_max > 0.0 && self.rng.random::<f64>() >= cfg.static_prior;
            let v = if moving {
                let s = cfg.speed_max * self.rng.random::<f64>().sqrt();
                Vec2::from_angle(std::f64::consts::TAU * self.rng.random::<f64>()) * s
            } else {
                Vec2::new(0.0, 0.0)
            };
            parts.push(Particle { c, v, r, moving, w: 1.0 / n as f64 });
        }
        self.tracks.push(Track {
            id: self.next_id,
            particles: parts,
            existence: 0.5,
            last_return_t: t,
            returns: 0,
        });
        self.next_id += 1;
    }

    /// Each track's summary discs (see the module docs), appended to `out`.
    pub fn discs(&self, out: &mut Vec<TrackedDisc>) {
        let min_w = self.cfg.min_weight.max(1e-12);
        for tr in &self.tracks {
            if tr.existence < self.cfg.min_existence {
                continue;
            }
            // Bin 0 stands still; bins 1-4 are the quadrants of the moving headings.
            let bin = |p: &Particle| {
                if p.moving {
                    let a = p.v.y.atan2(p.v.x).rem_euclid(std::f64::consts::TAU);
                    1 + ((a / std::f64::consts::FRAC_PI_2) as usize).min(3)
                } else {
                    0
                }
            };
            let mut bins = [Moments::default(); 5];
            for p in &tr.particles {
                bins[bin(p)].add(p);
            }
            out.extend(bins.iter().filter(|m| m.w >= min_w).map(|m| m.disc(tr)));
        }
    }

    /// Each track's weighted mean centre and velocity over all its particles, with its
    /// existence probability and how many returns it has owned: what a test compares
    /// with the true obstacles.
    pub fn estimates(&self) -> Vec<TrackEstimate> {
        self.tracks
            .iter()
            .map(|tr| {
                let (mut c, mut v, mut r) = (Vec2::new(0.0, 0.0), Vec2::new(0.0, 0.0), 0.0);
                for p in &tr.particles {
                    c = c + p.c * p.w;
                    v = v + p.v * p.w;
                    r += p.r * p.w;
                }
                TrackEstimate { track: tr.id, c, v, r, existence: tr.existence, returns: tr.returns }
            })
            .collect()
    }
}

/// A track's mean over its particles ([`Tracker::estimates`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackEstimate {
    /// The track.
    pub track: u64,
    /// Mean centre (world, m).
    pub c: Vec2,
    /// Mean velocity (world, m/s).
    pub v: Vec2,
    /// Mean radius (m).
    pub r: f64,
    /// Existence probability.
    pub existence: f64,
    /// Returns the track has owned.
    pub returns: usize,
}

/// Summary discs as a world: each moves at its velocity from time `t0` on.
pub struct TrackedWorld<'a> {
    /// The discs, placed at `t0`.
    pub discs: &'a [TrackedDisc],
    /// When the discs were where they say (s).
    pub t0: f64,
}

impl WorldOracle for TrackedWorld<'_> {
    fn shapes_at(&self, t: f64, out: &mut Vec<Shape>) {
        let dt = t - self.t0;
        out.extend(self.discs.iter().map(|d| Shape::Circle(Circle { c: d.c + d.v * dt, r: d.r })));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The readings of `beams` from `pose` against `discs` (exact, no noise), cut at 4 m.
    fn readings(pose: Pose2, beams: &[Beam], discs: &[Circle]) -> Vec<RangeReading> {
        beams
            .iter()
            .map(|b| {
                let o = pose.body_to_world(b.body_point(0.0));
                let u = Vec2::from_angle(pose.yaw + b.angle);
                discs.iter().filter_map(|c| ray_circle(o, u, c)).filter(|d| *d < 4.0).reduce(f64::min)
            })
            .collect()
    }

    /// Flies `steps` periods of 0.1 s with the pose and the discs `world(t)` give; returns
    /// the tracker afterwards.
    fn fly(steps: usize, pose: impl Fn(f64) -> Pose2, world: impl Fn(f64) -> Vec<Circle>) -> Tracker {
        let beams = Beam::default_three();
        let mut tr = Tracker::new(TrackerConfig::default()).unwrap();
        for k in 0..steps {
            let t = k as f64 * 0.1;
            let p = pose(t);
            tr.update(t, p, &beams, &readings(p, &beams, &world(t)), 4.0);
        }
        tr
    }

    fn only(tr: &Tracker) -> TrackEstimate {
        let e = tr.estimates();
        assert_eq!(e.len(), 1, "one obstacle, one track: {e:?}");
        e[0]
    }

    #[test]
    fn invalid_config_names_the_field() {
        let bad = |cfg: TrackerConfig| Tracker::new(cfg).unwrap_err().field;
        let d = TrackerConfig::default();
        assert_eq!(bad(TrackerConfig { particles: 4, ..d }), "tracker.particles");
        assert_eq!(bad(TrackerConfig { radius_max_m: 0.01, ..d }), "tracker.radius_max_m");
        assert_eq!(bad(TrackerConfig { speed_max: f64::NAN, ..d }), "tracker.speed_max");
        assert_eq!(bad(TrackerConfig { drop_below: 1.0, ..d }), "tracker.drop_below");
        assert_eq!(bad(TrackerConfig { max_tracks: 0, ..d }), "tracker.max_tracks");
        assert!(d.validate("tracker").is_ok());
    }

    #[test]
    fn a_mover_coming_down_the_front_beam_is_tracked_at_its_speed() {
        // The vehicle hovers at the origin facing +x; a disc closes at 0.3 m/s.
        let tr = fly(
            25,
            |_| Pose2::new(0.0, 0.0, 0.0),
            |t| vec![Circle { c: Vec2::new(3.0 - 0.3 * t, 0.0), r: 0.2 }],
        );
        let e = only(&tr);
        assert!((e.v.x + 0.3).abs() < 0.08, "closing speed: {:?}", e.v);
        assert!(e.v.y.abs() < 0.15, "no sideways motion shown: {:?}", e.v);
        // The beam ranges the near surface: the centre is that plus a radius.
        let near = 3.0 - 0.3 * 2.4 - 0.2;
        assert!((e.c.x - e.r - near).abs() < 0.1, "surface at {near}: {e:?}");
    }

    #[test]
    fn a_mover_keeping_pace_beside_the_vehicle_is_moving_not_a_wall() {
        // Both go +x at 0.4 m/s; the left beam returns the disc at 0.6 m all along.
        let run = |cfg: TrackerConfig| {
            let beams = Beam::default_three();
            let mut tr = Tracker::new(cfg).unwrap();
            for k in 0..30 {
                let t = k as f64 * 0.1;
                let pose = Pose2::new(0.4 * t, 0.0, 0.0);
                let disc = [Circle { c: Vec2::new(0.4 * t, 0.8), r: 0.2 }];
                tr.update(t, pose, &beams, &readings(pose, &beams, &disc), 4.0);
            }
            let still: f64 =
                tr.tracks.iter().flat_map(|t| &t.particles).filter(|p| !p.moving).map(|p| p.w).sum();
            assert!(still < 0.01, "a standing disc cannot stay beside a vehicle that moves: {still}");
            only(&tr)
        };
        // Movers that change velocity little are estimated closely...
        let e = run(TrackerConfig { accel_std: 0.1, ..TrackerConfig::default() });
        assert!((e.v.x - 0.4).abs() < 0.06 && e.v.y.abs() < 0.05, "velocity {:?}", e.v);
        assert!(e.existence > 0.9, "{e:?}");
        // ...and with the default random walk (strong, since movers turn back and swing),
        // it moves the right way at a speed the prior bound pulls down.
        let e = run(TrackerConfig::default());
        assert!(e.v.x > 0.2 && e.v.x < 0.45 && e.v.y.abs() < 0.05, "velocity {:?}", e.v);
    }

    #[test]
    fn a_cylinder_passed_by_stands_still() {
        // Flying +x at 0.5 m/s past a static disc 0.5 m to the left of the path.
        let tr = fly(
            30,
            |t| Pose2::new(-1.0 + 0.5 * t, 0.0, 0.0),
            |_| vec![Circle { c: Vec2::new(0.0, 0.7), r: 0.2 }],
        );
        let e = only(&tr);
        assert!(e.v.norm() < 0.1, "velocity {:?}", e.v);
        assert!((e.c - Vec2::new(0.0, 0.7)).norm() < 0.1, "centre {:?}", e.c);
    }

    #[test]
    fn a_ray_through_where_an_obstacle_stood_rules_it_out() {
        // Returned for half a second, then the beam passes where it stood.
        let beams = Beam::default_three();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let disc = [Circle { c: Vec2::new(1.5, 0.0), r: 0.2 }];
        let fly = |cfg: TrackerConfig, quiet: usize| {
            let mut tr = Tracker::new(cfg).unwrap();
            for k in 0..5 {
                tr.update(k as f64 * 0.1, pose, &beams, &readings(pose, &beams, &disc), 4.0);
            }
            assert_eq!(tr.track_count(), 1);
            for k in 5..5 + quiet {
                tr.update(k as f64 * 0.1, pose, &beams, &[None, None, None], 4.0);
            }
            tr
        };
        // What may move, or graze the ray, is kept only where it could be: off the ray.
        let tr = fly(TrackerConfig::default(), 3);
        let o = pose.position();
        let on_ray: f64 = tr.tracks[0]
            .particles
            .iter()
            .filter(|q| ray_circle(o, Vec2::from_angle(0.0), &Circle { c: q.c, r: q.r }).is_some())
            .map(|q| q.w)
            .sum();
        assert!(on_ray < 0.05, "hypotheses the empty ray passes through keep {on_ray} of the weight");
        // What can only stand where the ray now passes cannot exist: dropped in a few periods.
        let still = TrackerConfig { static_prior: 1.0, ..TrackerConfig::default() };
        assert_eq!(fly(still, 1).track_count(), 1, "one miss may be a dropout");
        assert_eq!(fly(still, 5).track_count(), 0);
    }

    #[test]
    fn a_track_nothing_contradicts_is_kept_until_forget_s() {
        let beams = Beam::default_three();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let disc = [Circle { c: Vec2::new(1.5, 0.0), r: 0.2 }];
        let mut tr = Tracker::new(TrackerConfig { forget_s: 1.0, ..TrackerConfig::default() }).unwrap();
        tr.update(0.0, pose, &beams, &readings(pose, &beams, &disc), 4.0);
        // Turned away: no beam points at it.
        let away = Pose2::new(0.0, 0.0, std::f64::consts::PI * 0.75);
        for k in 1..=10 {
            tr.update(k as f64 * 0.1, away, &beams, &[None, None, None], 4.0);
        }
        assert_eq!(tr.track_count(), 1, "kept until forget_s");
        tr.update(1.1, away, &beams, &[None, None, None], 4.0);
        assert_eq!(tr.track_count(), 0, "forgotten after forget_s");
    }

    #[test]
    fn the_same_readings_give_the_same_tracks_and_clear_restarts() {
        let run = |tr: &mut Tracker| {
            let beams = Beam::default_three();
            let mut out = Vec::new();
            for k in 0..20 {
                let t = k as f64 * 0.1;
                let pose = Pose2::new(0.5 * t, 0.0, 0.1 * t);
                let w = [
                    Circle { c: Vec2::new(2.0, 0.3 - 0.2 * t), r: 0.15 },
                    Circle { c: Vec2::new(1.0, 0.9), r: 0.3 },
                ];
                tr.update(t, pose, &beams, &readings(pose, &beams, &w), 4.0);
            }
            tr.discs(&mut out);
            out
        };
        let mut a = Tracker::new(TrackerConfig::default()).unwrap();
        let first = run(&mut a);
        assert!(!first.is_empty());
        a.clear();
        assert_eq!(a.track_count(), 0);
        assert_eq!(run(&mut a), first, "clear restarts the random numbers");
        // Time going backwards is a new episode.
        assert_eq!(run(&mut a), first);
        let mut other = Tracker::new(TrackerConfig { seed: 9, ..TrackerConfig::default() }).unwrap();
        assert_ne!(run(&mut other), first, "the seed matters");
    }

    #[test]
    fn the_tracked_world_moves_each_disc_at_its_velocity() {
        let d = TrackedDisc {
            track: 0,
            c: Vec2::new(1.0, 2.0),
            v: Vec2::new(0.5, -0.25),
            r: 0.3,
            weight: 1.0,
            existence: 1.0,
        };
        let w = TrackedWorld { discs: &[d], t0: 4.0 };
        let mut out = Vec::new();
        w.shapes_at(6.0, &mut out);
        assert_eq!(out, vec![Shape::Circle(Circle { c: Vec2::new(2.0, 1.5), r: 0.3 })]);
    }
}
