//! Training presets: the paper's four variants and `trinav-avoid`.
//!
//! | preset | map | S-shape in training | S-shape at execution | inputs |
//! |---|---|---|---|---|
//! | `paper-standard` | yes (2 x 2 m) | no | no | 68 |
//! | `paper-enhanced` | yes (2 x 2 m) | no | yes | 68 |
//! | `paper-nomap` | no | no | no | 10 |
//! | `paper-nomap-sshape` | no | yes | yes | 10 |
//! | `trinav-avoid` | yes (4 x 4 m) | no | no | 74 |
//! | `paper-standard-dagger` | yes (2 x 2 m) | no | no | 68 |
//! | `paper-enhanced-dagger` | yes (2 x 2 m) | no | yes | 68 |
//! | `paper-nomap-mix` | no | no | no | 10 |
//! | `paper-nomap-sshape-mix` | no | yes | yes | 10 |
//! | `trinav` | yes (4 x 4 m) | yes (+-0.25 rad) | yes (+-0.25 rad) | 90 |
//!
//! The `-dagger` presets are the paper's standard and enhanced variants (same actor, same
//! inputs, same vehicle and sensors) trained with an imitation term: PPO whose actor loss
//! also pulls the policy's mean towards the oracle planner's command in every state the
//! policy visits (DAgger labels), with a weight falling from 1 to 0 over the first half of
//! the run, the second half being plain PPO fine-tuning, over a mix of kinds of world
//! (the `paper-v1` and `dense` suites and four world families). `trinav` (`ppo-trinav`) is
//! `trinav-avoid`'s state trained the same way. The `-mix` presets are the no-map
//! variants trained with plain PPO over the same mix of worlds (imitation does not help a
//! state that cannot tell on which side the target lies). Measured in docs/training.md
//! ("Imitating the oracle" and after).
//!
//! Beyond the paper: `trinav-avoid` (a map policy that avoids an obstacle just before the
//! target) and `trinav-lab` (the paper's lab room, for real flights; docs/flight.md).
//!
//! `paper-enhanced` therefore trains exactly as `paper-standard` (a given seed gives the
//! same weights) and differs only in flight. The shipped policies are the best of four
//! seeds on validation layouts (`scripts/train-shipped.sh`, docs/training.md).
//!
//! Every preset uses the paper's PPO settings (SPEC section 9). Two budgets: the paper's
//! 55,296 steps, and our longer default (see [`Preset::long_steps`]) with which the shipped
//! policies were trained.
//!
//! Three departures from the paper's training setup, each measured (docs/training.md):
//! - worlds: the paper trains in one 20 x 20 m world with 16 static cylinders. A policy
//!   trained there for 400k steps reached 50 % on 20 x 20 high and 6 % on 5 x 5 high (both
//!   with moving obstacles it never saw), so the presets train on the suite's low /
//!   moderate / high cells of both sizes (layout seeds disjoint from every test seed);
//!   `world = { kind = "paper-training" }` restores the paper's world. The paper presets
//!   draw them from the `dense` suite, on which their shipped policies were trained and
//!   chosen; the imitation presets from a mix of suites and families;
//! - terminal reward R_bar = 50 (the paper does not state it; SPEC's default is 10): with
//!   10, a collision costs about as much as ten steps of shaping penalty while detouring,
//!   and at 300k steps the policy reached 33 % on 20 x 20 high against 65 % with 50;
//! - map presets: the paper's grid (SPEC 7 defaults: 2 x 2 m, 128 cells, sigma 16 cells).
//!   A 4 x 4 m grid ties with it on validation (four seeds each, best 66.3 against 65.6),
//!   but its 0.5 m target mark, combined by SPEC's min rule, erases every obstacle within
//!   1.5 m of the target, so a paper-state policy on it cannot avoid a cylinder just
//!   before the target. `trinav-avoid` keeps 4 x 4 m with a narrower target mark.

use crate::config::{NavEnvConfig, WorldDistribution};
use crate::reward::RewardConfig;
use crate::state::MemoryRanges;
use crate::teacher::{TeacherConfig, TeacherKnowledge};
use trinav_grid::GridConfig;
use trinav_planners::SShapeConfig;
use trinav_ppo::PpoConfig;
use trinav_sim::{Level, Suite, SuiteSize};

/// The paper's training budget (steps): the checkpoint it selected.
pub const PAPER_STEPS: u64 = 55_296;

/// A named training recipe.
#[derive(Debug, Clone)]
pub struct Preset {
    /// Preset name.
    pub name: &'static str,
    /// Method name used in tables (the paper's).
    pub method: &'static str,
    /// Environment.
    pub env: NavEnvConfig,
    /// PPO hyperparameters.
    pub ppo: PpoConfig,
    /// S-shape applied at execution (wrapping the learned planner).
    pub execution_sshape: Option<SShapeConfig>,
    /// Our default (long) budget in environment steps.
    pub long_steps: u64,
    /// Default seed.
    pub seed: u64,
}

/// Names of all presets: the paper's four variants, `trinav-avoid` and `trinav-lab`
/// (beyond the paper), the paper's variants with the better training procedure, `trinav`.
pub const PRESET_NAMES: [&str; 11] = [
    "paper-standard",
    "paper-enhanced",
    "paper-nomap",
    "paper-nomap-sshape",
    "trinav-avoid",
    "trinav-lab",
    "paper-standard-dagger",
    "paper-enhanced-dagger",
    "paper-nomap-mix",
    "paper-nomap-sshape-mix",
    "trinav",
];

/// PPO with the imitation term of the `-dagger` presets and `trinav`: the paper's
/// settings, imitation weight 1 on the squared gap of the mean, falling linearly to 0 at
/// half the run.
pub fn imitation_ppo() -> PpoConfig {
    PpoConfig { bc_coef: 1.0, bc_anneal_frac: 0.5, ..PpoConfig::paper() }
}

/// The `-dagger` presets' PPO: [`imitation_ppo`] plus the anchor term at weight 1 on the
/// hold anchors (nothing in range, the target dead ahead: command 0), which the paper's
/// state, holding |e| / pi, cannot otherwise learn to hold straight in (docs/training.md,
/// "Holding straight when nothing is seen").
pub fn dagger_ppo() -> PpoConfig {
    PpoConfig { anchor_coef: 1.0, ..imitation_ppo() }
}

/// `trinav`'s PPO: the imitation term at weight 1 falling to 0 over the whole run (not
/// half: with remembered ranges in the state, the PPO half of the usual schedule lost the
/// rooms, docs/training.md "Remembered ranges as an input") and the hold anchors at
/// weight 1 (without them the memory policies weave with nothing seen).
pub fn trinav_ppo() -> PpoConfig {
    PpoConfig { bc_coef: 1.0, bc_anneal_frac: 1.0, anchor_coef: 1.0, ..PpoConfig::paper() }
}

/// The `-mix` presets' PPO: the paper's settings plus the same anchor term. (With
/// S-shape an actor's command below 0.1 rad/s is S-shape's sweep in flight; the anchors
/// teach the actor that command where nothing is seen.)
pub fn nomap_mix_ppo() -> PpoConfig {
    PpoConfig { anchor_coef: 1.0, ..PpoConfig::paper() }
}

/// Width of `trinav-avoid`'s target mark (cells): 0.125 m at 32 cells/m, cut at 0.375 m.
pub const AVOID_TARGET_SIGMA_CELLS: f64 = 4.0;

/// Grid coverage of the paper's map presets (m): the paper's (and SPEC 7's) default.
pub const MAP_COVERAGE_M: f64 = 2.0;

/// Amplitude of `trinav`'s S-shape sweep (rad), in training and in flight: half the
/// paper's (SPEC 8), at the paper's threshold and frequency.
pub const TRINAV_SSHAPE_AMPLITUDE_RAD: f64 = 0.25;

/// Grid coverage of `trinav-avoid` (m): one of the paper's ablation values, the grid its
/// recipe was measured with (docs/training.md).
pub const AVOID_COVERAGE_M: f64 = 4.0;

/// The suites and families `trinav` trains over, one drawn per episode. `paper-v1`, not
/// `paper`: the shipped policies were trained and chosen on it, and a preset keeps the
/// worlds its weights came from.
pub const TRINAV_SUITES: [Suite; 6] =
    [Suite::PaperV1, Suite::Dense, Suite::Forest, Suite::Walls, Suite::Arena, Suite::Traffic];

/// The long budget used for the shipped policies.
pub const LONG_STEPS: u64 = 1_000_000;

/// Looks up a preset by name.
pub fn preset(name: &str) -> Option<Preset> {
    let cells: Vec<(SuiteSize, Level)> = [SuiteSize::S5, SuiteSize::S20]
        .into_iter()
        .flat_map(|s| [Level::Low, Level::Moderate, Level::High].into_iter().map(move |l| (s, l)))
        .collect();
    let base = NavEnvConfig {
        world: WorldDistribution::Suite { suite: Suite::Dense, cells: cells.clone() },
        reward: RewardConfig { r_bar: 50.0, ..RewardConfig::default() },
        ..NavEnvConfig::default()
    };
    let sshape = Some(SShapeConfig::default());
    // `ppo-trinav` sweeps half as far: +-0.25 rad gained 1.7 points over the five validation
    // suites where the paper's +-0.5 gained 1.3 (docs/training.md, "S-shape for ppo-trinav").
    let half_sshape =
        Some(SShapeConfig { amplitude: TRINAV_SSHAPE_AMPLITUDE_RAD, ..SShapeConfig::default() });
    // Map presets: the paper's 2 x 2 m coverage (see the module documentation).
    let grid = GridConfig { coverage_m: MAP_COVERAGE_M, ..GridConfig::default() };
    // (method, map, S-shape in training, S-shape at execution). Where S-shape is applied was
    // decided by measurement per variant (docs/training.md): with the map, training with it
    // gave 8 % / 37 % (5 x 5 / 20 x 20 high) against 30 % / 62 % when it is added only at
    // execution; without the map, training with it is better (33 % / 60 % vs 28 % / 44 %).
    let (method, use_map, s_train, s_exec) = match name {
        "paper-standard" => ("PPO-WithMap-NoSshape", true, None, None),
        "paper-enhanced" => ("PPO-WithMap-WithSshape", true, None, sshape),
        "paper-nomap" => ("PPO-NoMap-NoSshape", false, None, None),
        "paper-nomap-sshape" => ("PPO-NoMap-WithSshape", false, sshape, sshape),
        "trinav-avoid" => ("PPO-Avoid (beyond the paper)", true, None, None),
        "trinav-lab" => ("PPO-Lab (beyond the paper)", true, None, None),
        "paper-standard-dagger" => ("PPO-WithMap-NoSshape, DAgger-PPO", true, None, None),
        "paper-enhanced-dagger" => ("PPO-WithMap-WithSshape, DAgger-PPO", true, None, sshape),
        "paper-nomap-mix" => ("PPO-NoMap-NoSshape, over the families", false, None, None),
        "paper-nomap-sshape-mix" => ("PPO-NoMap-WithSshape, over the families", false, sshape, sshape),
        "trinav" => ("PPO-TriNav (beyond the paper)", true, half_sshape, half_sshape),
        _ => return None,
    };
    let name = PRESET_NAMES.iter().find(|n| **n == name).copied()?;
    let mut env = NavEnvConfig { use_map, sshape: s_train, grid, ..base };
    let imitates = name.ends_with("-dagger") || name == "trinav" || name == "trinav-lab";
    if imitates {
        env.teacher = Some(TeacherConfig::default());
    }
    if name == "trinav-avoid" || name == "trinav" {
        // The paper-standard environment on a 4 x 4 m grid with the four changes that let a
        // map policy avoid an obstacle just before the target (docs/training.md, "Why the
        // learned policies hit the single obstacle"): a narrow target mark (so the min rule
        // cannot erase obstacles near the target), a signed bearing, the current ranges
        // after the map (74 inputs) and the obstacle-on-the-line curriculum.
        env.grid.coverage_m = AVOID_COVERAGE_M;
        env.grid.target_sigma_cells = Some(AVOID_TARGET_SIGMA_CELLS);
        env.signed_bearing = true;
        env.map_with_ranges = true;
        env.randomization.blocker = Some(crate::config::Blocker::default());
    }
    if imitates || name.ends_with("-mix") {
        // Domain randomisation over kinds of world: a policy trained on cylinders alone
        // never sees a wall or a thin post, and fails among them (docs/training.md,
        // "Training over the world families"; for the paper's actor, "The paper's actor
        // over the families").
        env.world = WorldDistribution::Mix { suites: TRINAV_SUITES.to_vec(), cells };
    }
    if name == "trinav" {
        // The best-effort policy also remembers: 16 ranges to the nearest return of the last
        // 20 s around it (the shield's memory, as inputs), and imitates a teacher that knows
        // only the obstacles its beams have returned, which that memory lets it follow
        // (docs/training.md, "Remembered ranges as an input").
        env.memory_ranges = Some(MemoryRanges::default());
        env.teacher = Some(TeacherConfig { knows: TeacherKnowledge::Seen, ..TeacherConfig::default() });
    }
    if name == "trinav-lab" {
        // The paper's real-world setting: "the policy was trained from scratch to adapt to
        // the real-world setting". Random layouts of its 1.63 x 2.0 m room (walls seen by the
        // beams, 0.3 m/s), trinav-avoid's state changes on the paper's 2 x 2 m grid (the room
        // is 2 m long), and the flight's imperfections: Multi-ranger dropouts and Flow-deck
        // pose noise. It imitates the oracle, the weight falling to 0 at half the run
        // (docs/flight.md, "The lab policy").
        env.world = WorldDistribution::Lab;
        env.grid.target_sigma_cells = Some(AVOID_TARGET_SIGMA_CELLS);
        env.signed_bearing = true;
        env.map_with_ranges = true;
        env.randomization.dropout_prob = Some(0.05);
        env.randomization.pose_noise_xy_std = Some(0.01);
        env.randomization.pose_noise_yaw_std = Some(0.02);
    }
    Some(Preset {
        name,
        method,
        env,
        ppo: if name.ends_with("-dagger") {
            dagger_ppo()
        } else if name.ends_with("-mix") {
            nomap_mix_ppo()
        } else if name == "trinav" {
            trinav_ppo()
        } else if imitates {
            imitation_ppo()
        } else {
            PpoConfig::paper()
        },
        execution_sshape: s_exec,
        long_steps: LONG_STEPS,
        seed: 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_differ_as_documented() {
        for name in PRESET_NAMES {
            let p = preset(name).unwrap();
            p.env.validate().unwrap();
            assert_eq!(p.name, name);
        }
        assert!(preset("paper-bogus").is_none());
        let std = preset("paper-standard").unwrap();
        let enh = preset("paper-enhanced").unwrap();
        let nomap_s = preset("paper-nomap-sshape").unwrap();
        assert_eq!(std.env.grid, GridConfig::default(), "the paper presets use SPEC 7's grid");
        assert_eq!(std.env.grid.coverage_m, MAP_COVERAGE_M);
        assert_eq!(std.env.grid.n, 128);
        // The enhanced variant trains exactly as the standard one and adds S-shape in flight.
        assert_eq!(enh.env, std.env);
        assert!(std.execution_sshape.is_none() && enh.execution_sshape.is_some());
        // Without the map, S-shape is used in training and in flight.
        assert!(nomap_s.env.sshape.is_some() && nomap_s.execution_sshape.is_some());
        assert!(!nomap_s.env.use_map);
        // trinav-avoid is paper-standard on a 4 x 4 m grid with exactly the four documented
        // changes.
        let mut avoid = preset("trinav-avoid").unwrap().env;
        assert_eq!(avoid.grid.coverage_m, AVOID_COVERAGE_M);
        avoid.grid.coverage_m = MAP_COVERAGE_M;
        assert_eq!(avoid.grid.target_sigma_cells.take(), Some(AVOID_TARGET_SIGMA_CELLS));
        assert!(avoid.signed_bearing && avoid.map_with_ranges);
        assert!(avoid.randomization.blocker.take().is_some());
        avoid.signed_bearing = false;
        avoid.map_with_ranges = false;
        assert_eq!(avoid, std.env);
        // The -dagger presets are their paper variant plus the teacher and the imitation
        // term, trained over the families; trinav is trinav-avoid plus the same, with the
        // seen teacher and remembered ranges.
        for (dagger, paper) in [
            ("paper-standard-dagger", "paper-standard"),
            ("paper-enhanced-dagger", "paper-enhanced"),
            ("trinav", "trinav-avoid"),
        ] {
            let (d, p) = (preset(dagger).unwrap(), preset(paper).unwrap());
            let mut env = d.env.clone();
            let knows = if dagger == "trinav" { TeacherKnowledge::Seen } else { TeacherKnowledge::Oracle };
            assert_eq!(
                env.teacher.take(),
                Some(TeacherConfig { knows, ..TeacherConfig::default() }),
                "{dagger}"
            );
            let memory = (dagger == "trinav").then(MemoryRanges::default);
            assert_eq!(env.memory_ranges.take(), memory, "{dagger}");
            // trinav also sweeps, half as far as the paper, in training and in flight.
            let half = SShapeConfig { amplitude: TRINAV_SSHAPE_AMPLITUDE_RAD, ..SShapeConfig::default() };
            let sweep = (dagger == "trinav").then_some(half);
            assert_eq!(env.sshape.take(), sweep, "{dagger}");
            assert_eq!(
                d.execution_sshape,
                if dagger == "trinav" { sweep } else { p.execution_sshape },
                "{dagger}"
            );
            let WorldDistribution::Mix { suites, cells } = &env.world else {
                panic!("{dagger} trains over the mix of worlds")
            };
            assert_eq!(suites.as_slice(), TRINAV_SUITES.as_slice(), "{dagger}");
            env.world = WorldDistribution::Suite { suite: Suite::Dense, cells: cells.clone() };
            assert_eq!(env, p.env, "{dagger}");
            let ppo = if dagger == "trinav" { trinav_ppo() } else { dagger_ppo() };
            assert_eq!(d.ppo, ppo, "{dagger}");
        }
    }

    #[test]
    fn the_mix_presets_are_their_paper_variant_over_the_mix_of_worlds() {
        for (mix, paper) in
            [("paper-nomap-mix", "paper-nomap"), ("paper-nomap-sshape-mix", "paper-nomap-sshape")]
        {
            let (m, p) = (preset(mix).unwrap(), preset(paper).unwrap());
            let mut env = m.env.clone();
            let WorldDistribution::Mix { suites, cells } = &env.world else { panic!("{mix}") };
            assert_eq!(suites.as_slice(), TRINAV_SUITES.as_slice(), "{mix}");
            env.world = WorldDistribution::Suite { suite: Suite::Dense, cells: cells.clone() };
            assert_eq!(env, p.env, "{mix}");
            assert_eq!(p.ppo, PpoConfig::paper(), "{paper}");
            assert_eq!((m.ppo, m.execution_sshape), (nomap_mix_ppo(), p.execution_sshape), "{mix}");
        }
    }

    /// `trinav train --print-env` writes the preset's environment as TOML; reading it back
    /// with `--env-config` gives the same environment.
    #[test]
    fn preset_environments_round_trip_through_toml() {
        for name in PRESET_NAMES {
            let env = preset(name).unwrap().env;
            let text = toml::to_string(&env).unwrap();
            let back: NavEnvConfig = toml::from_str(&text).unwrap();
            assert_eq!(back, env, "{name}:\n{text}");
        }
    }
}
