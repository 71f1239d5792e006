//! The paper's reward (SPEC section 8), as a pure function of the step's quantities.

use serde::{Deserialize, Serialize};
use trinav_core::{error::check_range, ConfigError};

/// Reward coefficients and terminal magnitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// Weight of the progress term nu_dist (default 1/3).
    pub c1: f64,
    /// Weight of the heading term nu_angle (default 1/3).
    pub c2: f64,
    /// Weight of the grid term F(t) (default 1/3; ignored without the map).
    pub c3: f64,
    /// Terminal reward magnitude R_bar: +R_bar on success, -R_bar on collision or exit
    /// (default 10; the paper does not state it).
    pub r_bar: f64,
    /// Which form of the grid term F(t) (default `paper`).
    pub f_rule: FRule,
    /// Weight of a smoothness penalty on every running step, -c_smooth |r_t - r_{t-1}| /
    /// (r_max - r_min) on the applied yaw-rate commands (beyond the paper; in [0, 1],
    /// default 0: none).
    #[serde(skip_serializing_if = "is_zero")]
    pub c_smooth: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The form of the grid term F(t).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FRule {
    /// SPEC 8: 1 - l(t) while the target is in the grid (min G < 0), else
    /// -max(G) (1 - d_obs).
    #[default]
    Paper,
    /// Beyond the paper: the obstacle term -max(G) (1 - d_obs) on every step, plus 1 - l(t)
    /// while the target is in the grid (the paper drops the obstacle term then).
    ObstacleAlways,
    /// Beyond the paper: only the obstacle term -max(G) (1 - d_obs), on every step (no
    /// reward for being near the target, so nothing pays for lingering there).
    ObstacleOnly,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self { c1: 1.0 / 3.0, c2: 1.0 / 3.0, c3: 1.0 / 3.0, r_bar: 10.0, f_rule: FRule::Paper, c_smooth: 0.0 }
    }
}

impl RewardConfig {
    /// Validates ranges: each coefficient in [0, 1], R_bar in (0, 1000].
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("reward.c1", self.c1, 0.0, 1.0)?;
        check_range("reward.c2", self.c2, 0.0, 1.0)?;
        check_range("reward.c3", self.c3, 0.0, 1.0)?;
        check_range("reward.r_bar", self.r_bar, 1e-9, 1000.0)?;
        check_range("reward.c_smooth", self.c_smooth, 0.0, 1.0)?;
        Ok(())
    }
}

/// How the step ended, as far as the reward is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepEnd {
    /// The episode goes on (or was truncated by the step limit: no terminal reward).
    Running,
    /// The target was reached.
    Success,
    /// Collision with an obstacle or exit from the workspace.
    Failure,
}

/// The behavior-grid quantities the reward reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridTerm {
    /// The target is in the grid: SPEC 8's min(G) < 0 (its valley is there); with the
    /// grid's `target_combine = "none"`, which marks no valley, the map's own check that
    /// the target's cell lies inside.
    pub target_in_grid: bool,
    /// max(G): the strongest obstacle hill.
    pub max: f64,
    /// Distance from the robot to the max cell divided by half the grid diagonal, in [0, 1].
    pub d_obs: f64,
}

impl GridTerm {
    /// No target, no obstacle: F(t) = 0 (the no-map state, or the grid pass skipped).
    pub const NEUTRAL: GridTerm = GridTerm { target_in_grid: false, max: 0.0, d_obs: 1.0 };
}

/// The shaping terms of one step, for inspection and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardTerms {
    /// nu_dist: 0 when the (scaled) distance decreased, else -1.
    pub nu_dist: f64,
    /// nu_angle = -Psi(t).
    pub nu_angle: f64,
    /// F(t), or 0 without the map.
    pub grid: f64,
    /// The reward.
    pub total: f64,
}

/// Computes the reward. `l_prev`, `l` are the scaled distances to the target at t-1 and t,
/// `psi` the scaled bearing error |e| / pi at t, `grid` the map term (None: no-map variant,
/// which drops c3 F(t)).
pub fn reward(
    cfg: &RewardConfig,
    end: StepEnd,
    l_prev: f64,
    l: f64,
    psi: f64,
    grid: Option<GridTerm>,
) -> RewardTerms {
    let nu_dist = if l_prev - l > 0.0 { 0.0 } else { -1.0 };
    let nu_angle = -psi;
    // -max(G) (1 - d_obs). max(G) >= 0 whenever min(G) >= 0; with the target valley in
    // the grid the whole grid may be negative, and a valley is no obstacle.
    let obstacle = |g: &GridTerm| -g.max.max(0.0) * (1.0 - g.d_obs.clamp(0.0, 1.0));
    let target = |g: &GridTerm| g.target_in_grid.then_some(1.0 - l);
    let f = match (grid, cfg.f_rule) {
        (None, _) => 0.0,
        (Some(g), FRule::Paper) => target(&g).unwrap_or_else(|| obstacle(&g)),
        (Some(g), FRule::ObstacleAlways) => obstacle(&g) + target(&g).unwrap_or(0.0),
        (Some(g), FRule::ObstacleOnly) => obstacle(&g),
    };
    let shaped = cfg.c1 * nu_dist + cfg.c2 * nu_angle + if grid.is_some() { cfg.c3 * f } else { 0.0 };
    let total = match end {
        StepEnd::Success => cfg.r_bar,
        StepEnd::Failure => -cfg.r_bar,
        StepEnd::Running => shaped,
    };
    RewardTerms { nu_dist, nu_angle, grid: f, total }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> RewardConfig {
        RewardConfig::default()
    }
    const NO_TARGET: GridTerm = GridTerm::NEUTRAL;

    #[test]
    fn progress_and_no_progress() {
        let r = reward(&cfg(), StepEnd::Running, 0.5, 0.49, 0.0, Some(NO_TARGET));
        assert_eq!(r.nu_dist, 0.0);
        assert_eq!(r.total, 0.0);
        let r = reward(&cfg(), StepEnd::Running, 0.5, 0.5, 0.0, Some(NO_TARGET));
        assert_eq!(r.nu_dist, -1.0);
        assert!((r.total + 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn heading_term() {
        let r = reward(&cfg(), StepEnd::Running, 0.5, 0.4, 0.6, None);
        assert!((r.total + 0.2).abs() < 1e-12);
    }

    #[test]
    fn target_in_grid_rewards_closeness() {
        let g = GridTerm { target_in_grid: true, max: 0.9, d_obs: 0.1 };
        let r = reward(&cfg(), StepEnd::Running, 0.05, 0.04, 0.0, Some(g));
        assert!((r.grid - 0.96).abs() < 1e-12);
        assert!((r.total - 0.32).abs() < 1e-12);
    }

    #[test]
    fn obstacle_near_penalised_more_than_far() {
        let near = reward(
            &cfg(),
            StepEnd::Running,
            0.5,
            0.4,
            0.0,
            Some(GridTerm { target_in_grid: false, max: 1.0, d_obs: 0.1 }),
        );
        let far = reward(
            &cfg(),
            StepEnd::Running,
            0.5,
            0.4,
            0.0,
            Some(GridTerm { target_in_grid: false, max: 1.0, d_obs: 0.9 }),
        );
        assert!((near.grid + 0.9).abs() < 1e-12 && (far.grid + 0.1).abs() < 1e-12);
        assert!(near.total < far.total);
    }

    #[test]
    fn terminal_rewards_and_nomap() {
        assert_eq!(reward(&cfg(), StepEnd::Success, 0.5, 0.5, 1.0, None).total, 10.0);
        assert_eq!(reward(&cfg(), StepEnd::Failure, 0.5, 0.4, 0.0, Some(NO_TARGET)).total, -10.0);
        // Without the map, the grid term is dropped even if c3 is set.
        let r = reward(&cfg(), StepEnd::Running, 0.5, 0.5, 0.0, None);
        assert!((r.total + 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn f_rules_on_the_same_situation() {
        // Target in the grid and an obstacle hill near the robot.
        let g = GridTerm { target_in_grid: true, max: 0.8, d_obs: 0.25 };
        let f = |rule| {
            reward(&RewardConfig { f_rule: rule, ..cfg() }, StepEnd::Running, 0.3, 0.2, 0.0, Some(g)).grid
        };
        // Paper: 1 - l, the hill is ignored; obstacle-only: -0.8 * 0.75; both: 0.8 - 0.6.
        assert!((f(FRule::Paper) - 0.8).abs() < 1e-12);
        assert!((f(FRule::ObstacleOnly) + 0.6).abs() < 1e-12);
        assert!((f(FRule::ObstacleAlways) - 0.2).abs() < 1e-12);
        // Target outside the grid: all three are the obstacle term.
        let g = GridTerm { target_in_grid: false, max: 0.8, d_obs: 0.25 };
        let f = |rule| {
            reward(&RewardConfig { f_rule: rule, ..cfg() }, StepEnd::Running, 0.3, 0.2, 0.0, Some(g)).grid
        };
        for rule in [FRule::Paper, FRule::ObstacleOnly, FRule::ObstacleAlways] {
            assert!((f(rule) + 0.6).abs() < 1e-12, "{rule:?}");
        }
        let t: RewardConfig = toml::from_str("f_rule = \"obstacle-only\"").unwrap();
        assert_eq!(t.f_rule, FRule::ObstacleOnly);
    }

    #[test]
    fn validation_names_field() {
        let e = RewardConfig { c2: 1.5, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.field, "reward.c2");
    }
}
