//! The observer turns (pose, ranges, target) into the policy's state. The training
//! environment and the learned planner share it, so what the policy sees in flight is
//! built by exactly the code that built it in training.

use crate::reward::GridTerm;
use crate::state::{
    obs_len, target_terms_signed, write_map_state, write_memory_ranges, write_nomap_state, write_ranges,
    MemoryRanges,
};
use trinav_core::{Beam, Pose2, RangeReading, Vec2};
use trinav_grid::{BeamSample, GridConfig, GridError, GridMap, TargetCombine};
use trinav_planners::HitMemory;

/// What one observation step measured, in full precision, for the reward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observed {
    /// Scaled target distance at t-1.
    pub l_prev: f64,
    /// Scaled target distance at t.
    pub l: f64,
    /// Scaled bearing error at t.
    pub psi: f64,
    /// Grid quantities (neutral values without the map).
    pub grid: GridTerm,
}

/// Per-episode observation state: the grid map (with-map variants), the previous
/// step's l, Psi and ranges, and the distance divisor.
#[derive(Debug, Clone)]
pub struct Observer {
    grid: Option<GridMap>,
    beams: Vec<Beam>,
    samples: Vec<BeamSample>,
    ranges_prev: Vec<RangeReading>,
    max_range: f64,
    divisor: f64,
    l_prev: f64,
    psi_prev: f64,
    half_diag_m: f64,
    /// Whether [`Observer::observe`] reads min / max / argmax of G for the reward (one more
    /// pass over the grid). The learned planner and rewards with c3 = 0 do not need them.
    grid_stats: bool,
    /// Psi in the state is e / pi (signed) instead of |e| / pi.
    signed_bearing: bool,
    /// With the map, the ranges at t and t-1 follow the map state.
    map_ranges: bool,
    /// Ranges of this many steps before t-1 (newest first) appended to the state.
    history: usize,
    /// `history` past range rows, newest first.
    ranges_past: std::collections::VecDeque<Vec<RangeReading>>,
    /// The last applied command, scaled by `command_scale`, appended to the state.
    previous_command: bool,
    last_command: f64,
    command_scale: f64,
    /// Remembered ranges appended after everything else, and the returns behind them.
    memory: Option<(MemoryRanges, HitMemory)>,
}

impl Observer {
    /// An observer for `beams` (body frame) and, with `grid = Some`, a behavior grid map.
    pub fn new(grid: Option<GridConfig>, beams: &[Beam], max_range: f64) -> Result<Self, GridError> {
        let (grid, half_diag_m) = match grid {
            Some(cfg) => {
                let half = cfg.coverage_m * std::f64::consts::SQRT_2 / 2.0;
                (Some(GridMap::new(cfg)?), half)
            }
            None => (None, 1.0),
        };
        Ok(Self {
            grid,
            beams: beams.to_vec(),
            samples: beams
                .iter()
                .map(|b| BeamSample { angle: b.angle, mount_x: b.mount_x, mount_y: b.mount_y, range: None })
                .collect(),
            ranges_prev: vec![None; beams.len()],
            max_range,
            divisor: 1.0,
            l_prev: 0.0,
            psi_prev: 0.0,
            half_diag_m,
            grid_stats: true,
            signed_bearing: false,
            map_ranges: false,
            history: 0,
            ranges_past: std::collections::VecDeque::new(),
            previous_command: false,
            last_command: 0.0,
            command_scale: 1.0,
            memory: None,
        })
    }

    /// Whether Psi(t), Psi(t-1) in the state keep the bearing error's sign (default false,
    /// SPEC 8's |e| / pi). The reward always reads |e| / pi.
    pub fn with_signed_bearing(mut self, on: bool) -> Self {
        self.signed_bearing = on;
        self
    }

    /// With the map, append the normalised ranges at t and t-1 to the state (beyond
    /// SPEC 8; default false). No effect without the map, whose state has them already.
    pub fn with_ranges_after_map(mut self, on: bool) -> Self {
        self.map_ranges = on && self.grid.is_some();
        self
    }

    /// Append the ranges of the `k` steps before t-1 (t-2 ... t-1-k, normalised like the
    /// others, "no return" = 1) to the state (beyond SPEC 8; default 0). At the start of
    /// an episode the missing past repeats the first reading.
    pub fn with_range_history(mut self, k: usize) -> Self {
        self.history = k;
        self
    }

    /// Append the last applied yaw-rate command divided by `scale` (rad/s, > 0: the
    /// vehicle's bound, so the input lies in [-1, 1]) to the state, after everything else
    /// (beyond SPEC 8; default off). The caller reports each command with
    /// [`Observer::set_last_command`]; it is 0 at the start of an episode.
    pub fn with_previous_command(mut self, on: bool, scale: f64) -> Self {
        self.previous_command = on;
        self.command_scale = scale;
        self
    }

    /// Append the remembered ranges of `cfg` to the state, after every other input
    /// (beyond SPEC 8; default none). `cfg` must be valid ([`MemoryRanges::validate`]).
    pub fn with_memory_ranges(mut self, cfg: Option<MemoryRanges>) -> Result<Self, trinav_core::ConfigError> {
        self.memory = match cfg {
            Some(c) => {
                c.validate()?;
                Some((c, HitMemory::new(c.hit_memory()).map_err(|e| e.within("memory_ranges"))?))
            }
            None => None,
        };
        Ok(self)
    }

    /// Records the command applied after the last observation (for the next state).
    pub fn set_last_command(&mut self, r: f64) {
        self.last_command = r;
    }

    /// Writes the history, previous-command and remembered-range inputs into `out` (their
    /// slot at the end).
    fn write_extras(&self, t: f64, pose: Pose2, out: &mut [f32]) {
        let n = self.beams.len();
        for (k, row) in self.ranges_past.iter().enumerate() {
            for (o, r) in out[k * n..(k + 1) * n].iter_mut().zip(row) {
                *o = crate::state::normalised_range(*r, self.max_range);
            }
        }
        if self.previous_command {
            out[self.history * n] = (self.last_command / self.command_scale) as f32;
        }
        if let Some((cfg, mem)) = &self.memory {
            let at = self.history * n + usize::from(self.previous_command);
            let ages = (cfg.age_s > 0.0).then_some((t, cfg.age_s));
            write_memory_ranges(
                &mut out[at..at + cfg.inputs()],
                mem.points(),
                pose,
                cfg.reach_m,
                cfg.join_m,
                ages,
            );
        }
    }

    fn extras_len(&self) -> usize {
        self.history * self.beams.len()
            + usize::from(self.previous_command)
            + self.memory.as_ref().map_or(0, |(c, _)| c.inputs())
    }

    /// The state's left-right reflection: component `i` of the mirrored state is
    /// `sign[i]` times component `source[i]` (the grid's columns reversed, left and right
    /// beams swapped, a signed bearing and the previous command negated, the remembered
    /// sectors reversed), or `None` when the beams have no mirror image of each other.
    pub fn mirror(&self) -> Option<(Vec<usize>, Vec<f32>)> {
        let mut beam_of = Vec::with_capacity(self.beams.len());
        for b in &self.beams {
            let twin = self.beams.iter().position(|c| {
                trinav_core::angle::wrap_angle(c.angle + b.angle).abs() < 1e-9
                    && (c.mount_x - b.mount_x).abs() < 1e-9
                    && (c.mount_y + b.mount_y).abs() < 1e-9
            })?;
            beam_of.push(twin);
        }
        // (source, sign) of each component of the mirrored state, in the state's order.
        let mut map: Vec<(usize, f32)> = Vec::with_capacity(self.obs_len());
        if let Some(g) = &self.grid {
            let m = g.config().reduce_to;
            map.extend((0..m * m).map(|c| (c - c % m + (m - 1 - c % m), 1.0)));
        }
        let at = map.len();
        let psi = if self.signed_bearing { -1.0 } else { 1.0 };
        map.extend([(at, 1.0), (at + 1, psi), (at + 2, 1.0), (at + 3, psi)]);
        let range_rows = if self.grid.is_none() || self.map_ranges { 2 } else { 0 } + self.history;
        for _ in 0..range_rows {
            let at = map.len();
            map.extend(beam_of.iter().map(|&q| (at + q, 1.0)));
        }
        if self.previous_command {
            map.push((map.len(), -1.0));
        }
        if let Some((c, _)) = &self.memory {
            // The distances, then (with ages) the ages, each block's sectors reversed.
            for _ in 0..c.inputs() / c.sectors {
                let at = map.len();
                map.extend((0..c.sectors).map(|k| (at + (c.sectors - k) % c.sectors, 1.0)));
            }
        }
        let (source, sign): (Vec<usize>, Vec<f32>) = map.into_iter().unzip();
        debug_assert_eq!(source.len(), self.obs_len());
        Some((source, sign))
    }

    /// (l, Psi as the state shows it, |e| / pi for the reward).
    fn terms(&self, pose: Pose2, target: Vec2, divisor: f64) -> (f64, f64, f64) {
        let (l, e) = target_terms_signed(pose, target, divisor);
        (l, if self.signed_bearing { e } else { e.abs() }, e.abs())
    }

    /// Whether to compute the reward's grid quantities (default true). When false the
    /// returned [`GridTerm`] is [`GridTerm::NEUTRAL`], whose F(t) is 0.
    pub fn with_grid_stats(mut self, on: bool) -> Self {
        self.grid_stats = on;
        self
    }

    /// Length of the state vector.
    pub fn obs_len(&self) -> usize {
        let features = self.grid.as_ref().map(|g| g.config().feature_len()).unwrap_or(0);
        obs_len(self.grid.is_some(), features, self.beams.len())
            + if self.map_ranges { 2 * self.beams.len() } else { 0 }
            + self.extras_len()
    }

    /// Whether the state includes the grid map.
    pub fn uses_map(&self) -> bool {
        self.grid.is_some()
    }

    /// The grid map, if any (for inspection).
    pub fn grid(&self) -> Option<&GridMap> {
        self.grid.as_ref()
    }

    /// Starts an episode at time `t` (s): empty grid and memory at `pose`, then the first
    /// observation (with l(t-1) = l(t), Psi(t-1) = Psi(t), ranges(t-1) = ranges(t)).
    /// `divisor` scales the target distance (see [`crate::state::DistanceScale`]).
    pub fn reset(
        &mut self,
        t: f64,
        pose: Pose2,
        ranges: &[RangeReading],
        target: Vec2,
        divisor: f64,
        out: &mut [f32],
    ) -> GridTerm {
        self.divisor = divisor;
        if let Some(g) = self.grid.as_mut() {
            g.reset(pose.x, pose.y, pose.yaw);
        }
        let (l, psi_state, _) = self.terms(pose, target, divisor);
        self.l_prev = l;
        self.psi_prev = psi_state;
        self.ranges_prev.copy_from_slice(ranges);
        self.ranges_past.clear();
        self.ranges_past.extend((0..self.history).map(|_| ranges.to_vec()));
        self.last_command = 0.0;
        if let Some((_, mem)) = &mut self.memory {
            mem.clear();
        }
        self.observe(t, pose, ranges, target, out).grid
    }

    /// One step at time `t` (s): update the map (move + decay, marks) and the memory, then
    /// write the state into `out`. Returns the quantities the reward reads.
    pub fn observe(
        &mut self,
        t: f64,
        pose: Pose2,
        ranges: &[RangeReading],
        target: Vec2,
        out: &mut [f32],
    ) -> Observed {
        let (l, psi_state, psi) = self.terms(pose, target, self.divisor);
        let l_prev = self.l_prev;
        let term = match self.grid.as_mut() {
            Some(g) => {
                for (s, r) in self.samples.iter_mut().zip(ranges) {
                    s.range = *r;
                }
                g.step(pose.x, pose.y, pose.yaw, &self.samples, Some((target.x, target.y)));
                let m = g.features().len() + 4;
                write_map_state(&mut out[..m], g.features(), l, psi_state, self.l_prev, self.psi_prev);
                if self.map_ranges {
                    write_ranges(&mut out[m..], ranges, &self.ranges_prev, self.max_range);
                }
                if self.grid_stats {
                    let st = g.stats();
                    let d = st.argmax_body.0.hypot(st.argmax_body.1) / self.half_diag_m;
                    // SPEC 8 reads "target in the grid" off min(G) < 0; with no valley
                    // marked the map's own check answers it, so F(t) keeps both branches.
                    let target_in_grid = match g.config().target_combine {
                        TargetCombine::None => g.target_in_grid(),
                        _ => st.min < 0.0,
                    };
                    GridTerm { target_in_grid, max: st.max as f64, d_obs: d.clamp(0.0, 1.0) }
                } else {
                    GridTerm::NEUTRAL
                }
            }
            None => {
                write_nomap_state(
                    out,
                    l,
                    psi_state,
                    self.l_prev,
                    self.psi_prev,
                    ranges,
                    &self.ranges_prev,
                    self.max_range,
                );
                GridTerm::NEUTRAL
            }
        };
        if let Some((_, mem)) = &mut self.memory {
            mem.add(t, pose, &self.beams, ranges);
        }
        let base = out.len() - self.extras_len();
        self.write_extras(t, pose, &mut out[base..]);
        if self.history > 0 {
            // t-1 becomes t-2 for the next state.
            let mut oldest = self.ranges_past.pop_back().unwrap_or_default();
            oldest.clear();
            oldest.extend_from_slice(&self.ranges_prev);
            self.ranges_past.push_front(oldest);
        }
        self.l_prev = l;
        self.psi_prev = psi_state;
        self.ranges_prev.copy_from_slice(ranges);
        Observed { l_prev, l, psi, grid: term }
    }
}
