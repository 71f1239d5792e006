//! The paper's results tables as typed data, so `trinav reproduce` can print every number
//! of ours beside the paper's own.
//!
//! Numbers are copied verbatim from the LaTeX source (`shared/seed/000_*.txt`); nothing is
//! parsed at run time. Each table carries its LaTeX label, its caption and the setting it
//! was measured in, taken from the paper's text (see `docs/paper-numbers.md`).
//!
//! Units: success in percent (0..=100), plan time in milliseconds per step, path length and
//! clearance in metres (clearance to obstacle centres, the paper's formula), smoothness in
//! radians (sum of turning angles), energy in joules.
//!
//! Method names: the paper prints the no-map S-shape variant both as
//! `PPO-NoMap-WithSshape` and `PPO-NoGrid-WithSshape`; both are [`MethodId::PpoNoMapSshape`]
//! here (the row keeps the spelling as printed in [`EnvRow::as_printed`]).

use crate::method::MethodId;
use trinav_sim::Level;

/// A mean and a standard deviation, as the paper prints `9.37 ± 1.20`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanStd {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (over episodes).
    pub std: f64,
}

const fn ms(mean: f64, std: f64) -> MeanStd {
    MeanStd { mean, std }
}

/// The metric columns shared by the simulation tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Success rate (%).
    pub success_pct: f64,
    /// Average planning time per step (ms).
    pub plan_time_ms: f64,
    /// Path length (m), mean ± std.
    pub path_length_m: MeanStd,
    /// Average clearance (m), mean ± std; `None` where the paper prints N/A (no obstacles).
    pub clearance_m: Option<MeanStd>,
    /// Smoothness (rad), mean ± std.
    pub smoothness: MeanStd,
    /// Battery consumption (J), mean ± std; only the S-shape tables report it.
    pub energy_j: Option<MeanStd>,
}

const fn met(
    success: f64,
    plan: f64,
    path: (f64, f64),
    clearance: Option<(f64, f64)>,
    smooth: (f64, f64),
) -> Metrics {
    Metrics {
        success_pct: success,
        plan_time_ms: plan,
        path_length_m: ms(path.0, path.1),
        clearance_m: match clearance {
            Some((m, s)) => Some(ms(m, s)),
            None => None,
        },
        smoothness: ms(smooth.0, smooth.1),
        energy_j: None,
    }
}

const fn with_energy(m: Metrics, mean: f64, std: f64) -> Metrics {
    Metrics { energy_j: Some(ms(mean, std)), ..m }
}

/// Where a table's numbers were measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setting {
    /// Simulation (Webots, Crazyflie 2.1) in one suite cell with one method.
    Sim {
        /// World side (m): 5 or 20.
        size_m: u32,
        /// Congestion level.
        level: Level,
        /// Method evaluated (all ablation rows vary one parameter of this method).
        method: MethodId,
    },
    /// Simulation, every method in every level of one world size.
    SimAllLevels {
        /// World side (m): 5 or 20.
        size_m: u32,
    },
    /// Real Crazyflie 2.1 flights in a 1.63 x 2.0 m room, cylinders of radius 0.05 m,
    /// altitude 0.4 m, policy trained in Gazebo (CrazySim).
    RealWorld {
        /// Number of static obstacles.
        static_obstacles: u32,
        /// Number of dynamic (pendulum) obstacles.
        dynamic_obstacles: u32,
    },
    /// A property of the trained model, not an experiment.
    Model,
    /// The definition of the test suite (both sizes), not a measurement.
    SuiteDefinition,
}

/// Identification of one table of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableInfo {
    /// The LaTeX label, e.g. `tab:env_comparison_5`.
    pub label: &'static str,
    /// The caption as printed (LaTeX math simplified to text).
    pub caption: &'static str,
    /// Where the numbers were measured.
    pub setting: Setting,
    /// How we know the setting, and anything ambiguous about the table.
    pub note: &'static str,
}

// ---------------------------------------------------------------------------------------
// Environment comparison (tab:env_comparison_5, tab:env_comparison_20)
// ---------------------------------------------------------------------------------------

/// One row of an environment-comparison table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvRow {
    /// Congestion level.
    pub level: Level,
    /// Method (normalised).
    pub method: MethodId,
    /// The method name exactly as printed in this row.
    pub as_printed: &'static str,
    /// The row's numbers.
    pub metrics: Metrics,
}

/// An environment-comparison table: five methods x four levels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvTable {
    /// Label, caption, setting.
    pub info: TableInfo,
    /// World side (m).
    pub size_m: u32,
    /// 20 rows, level-major in the paper's order.
    pub rows: &'static [EnvRow],
}

const fn env(level: Level, method: MethodId, as_printed: &'static str, metrics: Metrics) -> EnvRow {
    EnvRow { level, method, as_printed, metrics }
}

use Level as L;
use MethodId as M;

/// `tab:env_comparison_5`: performance in the 5 x 5 m environments.
pub const ENV_COMPARISON_5: EnvTable = EnvTable {
    info: TableInfo {
        label: "tab:env_comparison_5",
        caption: "Performance Comparison Across Different Scenarios for 5 x 5 Environment",
        setting: Setting::SimAllLevels { size_m: 5 },
        note: "Rows of the low/moderate/high blocks print the no-map S-shape method as \
               PPO-NoGrid-WithSshape. Plan times of the PPO methods (100-167 ms) are higher \
               than in the 20 x 20 table (33-81 ms) although the networks are the same.",
    },
    size_m: 5,
    rows: &[
        env(L::None, M::PpoNoMap, "PPO-NoMap-NoSshape", met(100.0, 101.84, (2.59, 0.48), None, (4.01, 1.14))),
        env(
            L::None,
            M::PpoNoMapSshape,
            "PPO-NoMap-WithSshape",
            met(100.0, 101.85, (2.59, 0.48), None, (4.02, 1.11)),
        ),
        env(
            L::None,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(100.0, 166.69, (2.57, 0.48), None, (2.34, 1.06)),
        ),
        env(
            L::None,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(100.0, 166.30, (2.57, 0.48), None, (2.61, 1.02)),
        ),
        env(L::None, M::Mpc, "MPC", met(100.0, 33.20, (2.44, 0.32), None, (2.35, 1.07))),
        env(
            L::Low,
            M::PpoNoMap,
            "PPO-NoMap-NoSshape",
            met(94.0, 102.05, (2.57, 0.48), Some((1.66, 0.31)), (3.97, 1.15)),
        ),
        env(
            L::Low,
            M::PpoNoMapSshape,
            "PPO-NoGrid-WithSshape",
            met(93.0, 102.30, (2.56, 0.48), Some((1.66, 0.31)), (3.98, 1.08)),
        ),
        env(
            L::Low,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(99.0, 165.14, (2.61, 0.54), Some((1.64, 0.31)), (2.74, 1.60)),
        ),
        env(
            L::Low,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(98.0, 164.36, (2.60, 0.52), Some((1.65, 0.31)), (2.90, 1.44)),
        ),
        env(L::Low, M::Mpc, "MPC", met(98.0, 35.57, (2.43, 0.33), Some((1.66, 0.31)), (2.45, 1.23))),
        env(
            L::Moderate,
            M::PpoNoMap,
            "PPO-NoMap-NoSshape",
            met(87.0, 100.35, (2.62, 0.47), Some((1.20, 0.15)), (4.01, 1.14)),
        ),
        env(
            L::Moderate,
            M::PpoNoMapSshape,
            "PPO-NoGrid-WithSshape",
            met(89.0, 100.66, (2.61, 0.48), Some((1.19, 0.16)), (4.02, 1.10)),
        ),
        env(
            L::Moderate,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(94.0, 165.75, (2.63, 0.50), Some((1.20, 0.14)), (3.00, 1.43)),
        ),
        env(
            L::Moderate,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(96.0, 165.04, (2.69, 0.57), Some((1.20, 0.14)), (3.33, 1.48)),
        ),
        env(L::Moderate, M::Mpc, "MPC", met(91.0, 31.78, (2.45, 0.31), Some((1.26, 0.16)), (2.69, 1.24))),
        env(
            L::High,
            M::PpoNoMap,
            "PPO-NoMap-NoSshape",
            met(79.0, 99.98, (2.64, 0.46), Some((1.10, 0.05)), (4.39, 1.58)),
        ),
        env(
            L::High,
            M::PpoNoMapSshape,
            "PPO-NoGrid-WithSshape",
            met(81.0, 100.77, (2.62, 0.46), Some((1.10, 0.05)), (4.25, 1.40)),
        ),
        env(
            L::High,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(88.0, 163.20, (2.80, 0.78), Some((1.11, 0.07)), (3.79, 2.34)),
        ),
        env(
            L::High,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(94.0, 158.62, (2.97, 0.98), Some((1.10, 0.08)), (4.24, 2.55)),
        ),
        env(L::High, M::Mpc, "MPC", met(90.0, 74.49, (2.50, 0.36), Some((1.19, 0.06)), (4.18, 2.59))),
    ],
};

/// `tab:env_comparison_20`: performance in the 20 x 20 m environments.
pub const ENV_COMPARISON_20: EnvTable = EnvTable {
    info: TableInfo {
        label: "tab:env_comparison_20",
        caption: "Performance Comparison Across Different Scenarios for 20 x 20 Environment",
        setting: Setting::SimAllLevels { size_m: 20 },
        note: "The moderate PPO-WithMap-NoSshape row is identical, digit for digit, to the \
               default row of every grid and reward ablation table.",
    },
    size_m: 20,
    rows: &[
        env(L::None, M::PpoNoMap, "PPO-NoMap-NoSshape", met(100.0, 33.07, (9.23, 1.04), None, (12.17, 2.22))),
        env(
            L::None,
            M::PpoNoMapSshape,
            "PPO-NoMap-WithSshape",
            met(100.0, 33.21, (9.22, 1.05), None, (12.24, 1.94)),
        ),
        env(
            L::None,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(100.0, 80.58, (9.15, 1.07), None, (2.74, 0.92)),
        ),
        env(
            L::None,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(100.0, 80.20, (9.15, 1.06), None, (5.67, 1.14)),
        ),
        env(L::None, M::Mpc, "MPC", met(100.0, 35.79, (8.97, 1.00), None, (2.66, 1.18))),
        env(
            L::Low,
            M::PpoNoMap,
            "PPO-NoMap-NoSshape",
            met(87.0, 33.19, (9.11, 1.02), Some((3.07, 0.48)), (12.21, 2.15)),
        ),
        env(
            L::Low,
            M::PpoNoMapSshape,
            "PPO-NoMap-WithSshape",
            met(88.0, 33.21, (9.13, 1.02), Some((3.09, 0.52)), (12.13, 1.91)),
        ),
        env(
            L::Low,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(97.0, 79.27, (9.22, 1.25), Some((3.05, 0.49)), (3.54, 1.80)),
        ),
        env(
            L::Low,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(97.0, 79.77, (9.25, 1.23), Some((3.04, 0.48)), (6.17, 1.76)),
        ),
        env(L::Low, M::Mpc, "MPC", met(92.0, 34.55, (8.91, 0.97), Some((3.06, 0.49)), (2.97, 1.47))),
        env(
            L::Moderate,
            M::PpoNoMap,
            "PPO-NoMap-NoSshape",
            met(75.0, 33.12, (9.29, 1.05), Some((1.76, 0.34)), (12.14, 2.02)),
        ),
        env(
            L::Moderate,
            M::PpoNoMapSshape,
            "PPO-NoMap-WithSshape",
            met(75.0, 32.68, (9.28, 1.06), Some((1.76, 0.34)), (12.25, 1.86)),
        ),
        env(
            L::Moderate,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(90.0, 77.77, (9.37, 1.20), Some((1.70, 0.36)), (4.51, 2.44)),
        ),
        env(
            L::Moderate,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(92.0, 79.03, (9.38, 1.12), Some((1.71, 0.34)), (6.90, 2.08)),
        ),
        env(L::Moderate, M::Mpc, "MPC", met(80.0, 29.42, (8.92, 0.95), Some((1.71, 0.33)), (3.04, 1.40))),
        env(
            L::High,
            M::PpoNoMap,
            "PPO-NoMap-NoSshape",
            met(62.0, 33.42, (9.18, 0.98), Some((1.34, 0.27)), (12.07, 1.95)),
        ),
        env(
            L::High,
            M::PpoNoMapSshape,
            "PPO-NoMap-WithSshape",
            met(62.0, 33.33, (9.19, 0.99), Some((1.34, 0.27)), (12.24, 1.69)),
        ),
        env(
            L::High,
            M::PpoStandard,
            "PPO-WithMap-NoSshape",
            met(79.0, 79.06, (9.41, 1.14), Some((1.29, 0.26)), (5.78, 3.16)),
        ),
        env(
            L::High,
            M::PpoEnhanced,
            "PPO-WithMap-WithSshape",
            met(83.0, 79.69, (9.55, 1.29), Some((1.28, 0.26)), (8.06, 2.83)),
        ),
        env(L::High, M::Mpc, "MPC", met(71.0, 35.91, (8.95, 0.95), Some((1.33, 0.25)), (3.67, 1.90))),
    ],
};

/// The environment-comparison table for a world side of 5 or 20 m.
pub fn env_table(size_m: u32) -> Option<&'static EnvTable> {
    match size_m {
        5 => Some(&ENV_COMPARISON_5),
        20 => Some(&ENV_COMPARISON_20),
        _ => None,
    }
}

/// The 20 rows of the environment comparison for a world side of 5 or 20 m; empty for any
/// other size.
pub fn env_comparison(size_m: u32) -> &'static [EnvRow] {
    env_table(size_m).map_or(&[], |t| t.rows)
}

/// One row of the environment comparison.
pub fn env_row(method: MethodId, size_m: u32, level: Level) -> Option<&'static EnvRow> {
    env_comparison(size_m).iter().find(|r| r.method == method && r.level == level)
}

// ---------------------------------------------------------------------------------------
// Test environments (tab:env_types)
// ---------------------------------------------------------------------------------------

/// One row of `tab:env_types`: obstacle counts of a suite cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnvTypeRow {
    /// World side (m).
    pub size_m: u32,
    /// Congestion level.
    pub level: Level,
    /// Number of static obstacles.
    pub static_obstacles: u32,
    /// Number of dynamic obstacles.
    pub dynamic_obstacles: u32,
}

const fn et(size_m: u32, level: Level, s: u32, d: u32) -> EnvTypeRow {
    EnvTypeRow { size_m, level, static_obstacles: s, dynamic_obstacles: d }
}

/// Label and caption of [`ENV_TYPES`].
pub const ENV_TYPES_INFO: TableInfo = TableInfo {
    label: "tab:env_types",
    caption: "Test environments with increasing levels of congestion used for evaluation.",
    setting: Setting::SuiteDefinition,
    note: "Obstacle radii and dynamic-obstacle \
           paths are not given for the suite; the training world uses radius 0.2 m.",
};

/// `tab:env_types`: "Test environments with increasing levels of congestion used for
/// evaluation."
pub const ENV_TYPES: [EnvTypeRow; 8] = [
    et(5, L::None, 0, 0),
    et(5, L::Low, 1, 1),
    et(5, L::Moderate, 2, 2),
    et(5, L::High, 4, 4),
    et(20, L::None, 0, 0),
    et(20, L::Low, 4, 4),
    et(20, L::Moderate, 8, 8),
    et(20, L::High, 16, 16),
];

// ---------------------------------------------------------------------------------------
// Ablations
// ---------------------------------------------------------------------------------------

/// One row of an ablation table: the varied parameter and the row's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AblationRow<P: 'static> {
    /// The parameter value, typed.
    pub param: P,
    /// The parameter as the paper prints it (first column), e.g. `2 × 2` or `(0.8)2π`.
    pub param_label: &'static str,
    /// Whether this row is the paper's default configuration.
    pub is_default: bool,
    /// The row's numbers.
    pub metrics: Metrics,
}

/// An ablation table: one parameter varied, everything else at the paper's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AblationTable<P: 'static> {
    /// Label, caption, setting.
    pub info: TableInfo,
    /// Name of the varied parameter (with unit).
    pub param_name: &'static str,
    /// The rows in the paper's order.
    pub rows: &'static [AblationRow<P>],
}

impl<P> AblationTable<P> {
    /// The row marked as the paper's default configuration.
    pub fn default_row(&self) -> Option<&'static AblationRow<P>> {
        self.rows.iter().find(|r| r.is_default)
    }

    /// The rows without their typed parameter, for uniform printing.
    pub fn labelled_rows(&self) -> Vec<LabelledRow> {
        self.rows
            .iter()
            .map(|r| LabelledRow { param_label: r.param_label, is_default: r.is_default, metrics: r.metrics })
            .collect()
    }
}

/// An ablation row without its typed parameter (see [`ablation_tables`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelledRow {
    /// The parameter as the paper prints it.
    pub param_label: &'static str,
    /// Whether this row is the paper's default configuration.
    pub is_default: bool,
    /// The row's numbers.
    pub metrics: Metrics,
}

/// An ablation table without its typed parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledTable {
    /// Label, caption, setting.
    pub info: &'static TableInfo,
    /// Name of the varied parameter.
    pub param_name: &'static str,
    /// The rows in the paper's order.
    pub rows: Vec<LabelledRow>,
}

fn labelled<P>(t: &'static AblationTable<P>) -> LabelledTable {
    LabelledTable { info: &t.info, param_name: t.param_name, rows: t.labelled_rows() }
}

/// The nine ablation tables (six grid, reward, S-shape A and omega) in the paper's order,
/// untyped, for printing beside our results.
pub fn ablation_tables() -> Vec<LabelledTable> {
    vec![
        labelled(&SIGMA_ABLATION),
        labelled(&RHO_ABLATION),
        labelled(&COVERAGE_ABLATION),
        labelled(&RESOLUTION_ABLATION),
        labelled(&REDUCTION_SIZE_ABLATION),
        labelled(&REDUCTION_OPERATOR_ABLATION),
        labelled(&REWARD_ABLATION),
        labelled(&SSHAPE_AMPLITUDE),
        labelled(&SSHAPE_FREQUENCY),
    ]
}

/// One ablation table by its LaTeX label, e.g. `tab:sigma_ablation`.
pub fn ablation_table(label: &str) -> Option<LabelledTable> {
    ablation_tables().into_iter().find(|t| t.info.label == label)
}

const fn ab<P>(param: P, param_label: &'static str, is_default: bool, metrics: Metrics) -> AblationRow<P> {
    AblationRow { param, param_label, is_default, metrics }
}

/// The setting of every grid-map and reward ablation: "The tests were conducted in a
/// 20 x 20 m² environment under moderate obstacle density conditions" (Sec. "Ablation
/// Study for Grid Map"); the method is the standard one (PPO-WithMap-NoSshape): the
/// default rows equal that method's 20 x 20 moderate row of `tab:env_comparison_20`.
pub const ABLATION_SETTING: Setting =
    Setting::Sim { size_m: 20, level: Level::Moderate, method: MethodId::PpoStandard };

const ABLATION_NOTE: &str = "Setting from the text: 20 x 20 m, moderate density. The method is not \
     named; the default row equals PPO-WithMap-NoSshape's 20 x 20 moderate row, so it is the \
     standard method.";

/// The paper's default configuration row, shared by every grid and reward ablation.
const DEFAULT_ROW: Metrics = met(90.0, 77.77, (9.37, 1.20), Some((1.70, 0.36)), (4.51, 2.44));

/// `tab:sigma_ablation`: Gaussian spread sigma (cells).
pub const SIGMA_ABLATION: AblationTable<f64> = AblationTable {
    info: TableInfo {
        label: "tab:sigma_ablation",
        caption: "Ablation Study on Gaussian Spread (sigma) in Grid Map",
        setting: ABLATION_SETTING,
        note: ABLATION_NOTE,
    },
    param_name: "sigma (cells)",
    rows: &[
        ab(2.0, "2", false, met(77.0, 80.77, (9.30, 1.06), Some((1.78, 0.36)), (3.00, 1.06))),
        ab(16.0, "16", true, DEFAULT_ROW),
        ab(64.0, "64", false, met(81.0, 84.24, (9.70, 1.38), Some((1.79, 0.35)), (4.91, 2.48))),
    ],
};

/// `tab:lambda_ablation`: forgetting factor rho.
pub const RHO_ABLATION: AblationTable<f64> = AblationTable {
    info: TableInfo {
        label: "tab:lambda_ablation",
        caption: "Ablation Study on Forgetting Factor (rho)",
        setting: ABLATION_SETTING,
        note: "The label says lambda, the table and text say rho. Setting as for every grid \
               ablation (20 x 20 m, moderate, standard method).",
    },
    param_name: "rho",
    rows: &[
        ab(0.1, "0.1", false, met(77.0, 80.92, (9.39, 1.07), Some((1.78, 0.35)), (3.65, 1.59))),
        ab(0.5, "0.5", false, met(82.0, 81.04, (9.51, 1.16), Some((1.76, 0.36)), (4.07, 2.17))),
        ab(0.95, "0.95", true, DEFAULT_ROW),
    ],
};

/// `tab:grid_coverage_area_ablation`: side of the square area the grid covers (m).
pub const COVERAGE_ABLATION: AblationTable<f64> = AblationTable {
    info: TableInfo {
        label: "tab:grid_coverage_area_ablation",
        caption: "Ablation Study on Grid Coverage Area Around Robot",
        setting: ABLATION_SETTING,
        note: "The paper does not say whether n or sigma changed with the coverage; we read \
               it as n = 128 and sigma = 16 cells kept, so cells per metre change.",
    },
    param_name: "coverage side (m)",
    rows: &[
        ab(1.0, "1 × 1", false, met(82.0, 80.45, (9.37, 1.09), Some((1.75, 0.37)), (3.42, 1.44))),
        ab(2.0, "2 × 2", true, DEFAULT_ROW),
        ab(4.0, "4 × 4", false, met(76.0, 81.16, (9.47, 1.19), Some((1.81, 0.31)), (5.70, 2.22))),
    ],
};

/// A grid resolution setting: `n` cells per side with the spread scaled alongside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Cells per side.
    pub n: u32,
    /// Gaussian spread (cells).
    pub sigma: f64,
}

/// `tab:grid_ablation`: grid resolution n (with sigma scaled as n / 8).
pub const RESOLUTION_ABLATION: AblationTable<Resolution> = AblationTable {
    info: TableInfo {
        label: "tab:grid_ablation",
        caption: "Ablation Study on Grid Resolution",
        setting: ABLATION_SETTING,
        note: ABLATION_NOTE,
    },
    param_name: "grid size n (sigma)",
    rows: &[
        ab(
            Resolution { n: 32, sigma: 4.0 },
            "32 × 32",
            false,
            met(81.0, 42.53, (9.47, 1.19), Some((1.75, 0.37)), (3.83, 2.19)),
        ),
        ab(Resolution { n: 128, sigma: 16.0 }, "128 × 128", true, DEFAULT_ROW),
        ab(
            Resolution { n: 256, sigma: 32.0 },
            "256 × 256",
            false,
            met(91.0, 193.03, (9.58, 1.11), Some((1.75, 0.35)), (5.87, 2.25)),
        ),
    ],
};

/// `tab:grid_reduction_ablation`: side m of the down-scaled grid g (m x m features).
pub const REDUCTION_SIZE_ABLATION: AblationTable<u32> = AblationTable {
    info: TableInfo {
        label: "tab:grid_reduction_ablation",
        caption: "Ablation Study on Down-Scaled Grid Map Size",
        setting: ABLATION_SETTING,
        note: "The text says the 16 x 16 policy has 260 inputs (256 + 4): the network was \
               kept at [64, 64].",
    },
    param_name: "reduction size m",
    rows: &[
        ab(4, "4 × 4", false, met(84.0, 81.46, (9.60, 1.08), Some((1.75, 0.35)), (10.87, 2.12))),
        ab(8, "8 × 8", true, DEFAULT_ROW),
        ab(16, "16 × 16", false, met(67.0, 81.76, (9.16, 0.96), Some((1.81, 0.34)), (3.21, 1.58))),
    ],
};

/// Block-reduction operator from G to g.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReductionOp {
    /// Max pooling.
    Max,
    /// Mean pooling (the paper's default).
    Mean,
}

/// `tab:reduction_method_ablation`: block-reduction operator.
pub const REDUCTION_OPERATOR_ABLATION: AblationTable<ReductionOp> = AblationTable {
    info: TableInfo {
        label: "tab:reduction_method_ablation",
        caption: "Ablation Study on Grid Reduction Operator",
        setting: ABLATION_SETTING,
        note: ABLATION_NOTE,
    },
    param_name: "reduction operator",
    rows: &[
        ab(ReductionOp::Max, "Max", false, met(81.0, 80.49, (9.57, 1.17), Some((1.77, 0.36)), (4.63, 2.65))),
        ab(ReductionOp::Mean, "Mean", true, DEFAULT_ROW),
    ],
};

/// Reward weights (c1 goal, c2 heading, c3 grid map).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardWeights {
    /// Goal-progress weight c1.
    pub c1: f64,
    /// Heading weight c2.
    pub c2: f64,
    /// Grid-map weight c3.
    pub c3: f64,
}

const fn rw(c1: f64, c2: f64, c3: f64) -> RewardWeights {
    RewardWeights { c1, c2, c3 }
}

/// `tab:reward_coeff`: reward coefficients.
pub const REWARD_ABLATION: AblationTable<RewardWeights> = AblationTable {
    info: TableInfo {
        label: "tab:reward_coeff",
        caption: "Ablation Study on Reward Function Coefficients (Goal Weight (c1), Heading \
                  Weight (c2), and Grid Map Weight (c3))",
        setting: ABLATION_SETTING,
        note: "The balanced row is printed 0.33/0.33/0.33 (SPEC: 1/3 each). Its setting is not \
               restated; its balanced row equals the grid-ablation default row, so the same \
               setting (20 x 20 m, moderate, standard method) is assumed.",
    },
    param_name: "(c1, c2, c3)",
    rows: &[
        ab(
            rw(0.1, 0.1, 0.8),
            "0.1, 0.1, 0.8",
            false,
            met(90.0, 76.39, (10.02, 1.03), Some((1.82, 0.43)), (5.68, 2.39)),
        ),
        ab(
            rw(0.1, 0.8, 0.1),
            "0.1, 0.8, 0.1",
            false,
            met(66.0, 79.30, (9.27, 0.99), Some((1.79, 0.35)), (6.56, 2.41)),
        ),
        ab(
            rw(0.8, 0.1, 0.1),
            "0.8, 0.1, 0.1",
            false,
            met(84.0, 78.40, (9.50, 1.11), Some((1.76, 0.36)), (3.49, 1.69)),
        ),
        ab(rw(0.33, 0.33, 0.33), "0.33, 0.33, 0.33", true, DEFAULT_ROW),
    ],
};

/// The setting of both S-shape tables: "high-congestion 20 x 20 m² environments" with the
/// enhanced method (A = 0 is "the standard method without S-shape movement").
pub const SSHAPE_SETTING: Setting =
    Setting::Sim { size_m: 20, level: Level::High, method: MethodId::PpoEnhanced };

const SSHAPE_DEFAULT: Metrics =
    with_energy(met(86.0, 78.08, (9.86, 1.41), Some((1.29, 0.26)), (8.12, 3.02)), 401.46, 42.96);

/// `tab:energy_comparison_A`: S-shape amplitude A (rad/s peak factor; omega = 0.8 * 2 pi).
pub const SSHAPE_AMPLITUDE: AblationTable<f64> = AblationTable {
    info: TableInfo {
        label: "tab:energy_comparison_A",
        caption: "Average battery consumption and safety comparison for different A values in \
                  high-congestion 20 x 20 m² environments.",
        setting: SSHAPE_SETTING,
        note: "omega fixed at 0.8 * 2 pi. These rows do not match tab:env_comparison_20 (20 x 20 \
               high): A = 0 (standard) gives 80 % here vs 79 % there, A = 0.5 (enhanced) 86 % vs \
               83 %: apparently a different set of test instances. Energy is Webots battery \
               consumption (J) from take-off to reaching the target.",
    },
    param_name: "A",
    rows: &[
        ab(
            0.0,
            "0",
            false,
            with_energy(met(80.0, 78.28, (9.74, 1.28), Some((1.30, 0.26)), (6.14, 3.35)), 397.53, 39.06),
        ),
        ab(0.5, "0.5", true, SSHAPE_DEFAULT),
        ab(
            1.0,
            "1.0",
            false,
            with_energy(met(82.0, 78.31, (9.86, 1.38), Some((1.30, 0.26)), (9.71, 2.75)), 401.77, 42.14),
        ),
    ],
};

/// `tab:energy_comparison_w`: S-shape angular frequency omega (rad/s; A = 0.5). The typed
/// parameter is omega in rad/s; the label gives the paper's `(k)2π` form.
pub const SSHAPE_FREQUENCY: AblationTable<f64> = AblationTable {
    info: TableInfo {
        label: "tab:energy_comparison_w",
        caption: "Average battery consumption and safety comparison for different omega values \
                  in high-congestion 20 x 20 m² environments.",
        setting: SSHAPE_SETTING,
        note: "A fixed at 0.5. The (0.8)2π row repeats the A = 0.5 row of \
               tab:energy_comparison_A.",
    },
    param_name: "omega (rad/s)",
    rows: &[
        ab(
            0.1 * std::f64::consts::TAU,
            "(0.1)2π",
            false,
            with_energy(met(79.0, 78.45, (9.74, 1.24), Some((1.29, 0.26)), (6.73, 2.98)), 397.80, 37.82),
        ),
        ab(0.8 * std::f64::consts::TAU, "(0.8)2π", true, SSHAPE_DEFAULT),
        ab(
            1.6 * std::f64::consts::TAU,
            "(1.6)2π",
            false,
            with_energy(met(80.0, 78.10, (9.71, 1.14), Some((1.31, 0.26)), (7.97, 2.39)), 396.88, 34.73),
        ),
    ],
};

// ---------------------------------------------------------------------------------------
// Model efficiency (tab:model_efficiency)
// ---------------------------------------------------------------------------------------

/// `tab:model_efficiency`: "Computational Resource Analysis of the Trained PPO Policy".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelEfficiency {
    /// Label, caption, setting.
    pub info: TableInfo,
    /// Network architecture as printed.
    pub architecture: &'static str,
    /// Total trainable parameters (actor and critic together).
    pub total_parameters: u64,
    /// Model size (memory footprint) in MB as printed.
    pub model_size_mb: f64,
    /// Observation dimension.
    pub observation_dim: u32,
    /// Action dimension (continuous).
    pub action_dim: u32,
    /// Average inference latency (ms).
    pub inference_latency_ms: f64,
    /// Maximum control frequency (Hz) as printed.
    pub max_control_frequency_hz: f64,
}

impl ModelEfficiency {
    /// Bytes of the parameters stored as f32 (4 bytes each): 69,132 for 17,283 parameters.
    /// The printed 0.0659 MB is this in MiB (2^20 bytes).
    pub fn parameter_bytes_f32(&self) -> u64 {
        self.total_parameters * 4
    }

    /// 1000 / latency: 1234.6 Hz for the printed 0.81 ms (the paper prints 1238.3 Hz, which
    /// implies a latency of 0.8076 ms before rounding).
    pub fn frequency_from_latency_hz(&self) -> f64 {
        1000.0 / self.inference_latency_ms
    }
}

/// The paper's model-efficiency table.
pub const MODEL_EFFICIENCY: ModelEfficiency = ModelEfficiency {
    info: TableInfo {
        label: "tab:model_efficiency",
        caption: "Computational Resource Analysis of the Trained PPO Policy",
        setting: Setting::Model,
        note: "17,283 = actor (68-64-64-1 + log-std) + critic (68-64-64-1). 0.0659 MB = \
               17,283 x 4 bytes in MiB (the text rounds to 0.066 MB). 1238.3 Hz is not \
               1000 / 0.81 = 1234.6 Hz: the latency was rounded. The hardware of the \
               latency measurement is not stated (the host PC is an Intel Core i7, 16 GB).",
    },
    architecture: "MLP [64, 64]",
    total_parameters: 17_283,
    model_size_mb: 0.0659,
    observation_dim: 68,
    action_dim: 1,
    inference_latency_ms: 0.81,
    max_control_frequency_hz: 1238.3,
};

// ---------------------------------------------------------------------------------------
// Real-world experiments
// ---------------------------------------------------------------------------------------

/// One real flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealEpisode {
    /// Episode letter as printed (a, b, c).
    pub episode: &'static str,
    /// Whether the target was reached (the `Goal` column where printed, else the text).
    pub reached_goal: bool,
    /// Path length (m).
    pub path_length_m: f64,
    /// Average clearance (m); `None` in the obstacle-free table.
    pub clearance_m: Option<f64>,
    /// Average planning time (ms).
    pub plan_time_ms: f64,
    /// Smoothness (rad).
    pub smoothness: f64,
}

/// A real-world results table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealTable {
    /// Label, caption, setting.
    pub info: TableInfo,
    /// The episodes.
    pub rows: &'static [RealEpisode],
}

const fn re(
    episode: &'static str,
    reached_goal: bool,
    path_length_m: f64,
    clearance_m: Option<f64>,
    plan_time_ms: f64,
    smoothness: f64,
) -> RealEpisode {
    RealEpisode { episode, reached_goal, path_length_m, clearance_m, plan_time_ms, smoothness }
}

const REAL_NOTE: &str = "Crazyflie 2.1 in a 1.63 x 2.0 m room, commands every 100 ms, policy \
     trained in Gazebo/CrazySim. The method is named only for the four-obstacle runs \
     (standard, no S-shape); assumed the same elsewhere. Smoothness and clearance over the \
     flown path.";

/// `tab:real_test_info_no_obstacle`.
pub const REAL_NO_OBSTACLE: RealTable = RealTable {
    info: TableInfo {
        label: "tab:real_test_info_no_obstacle",
        caption: "Quantitative results of real-world UAV navigation experiments in an \
                  obstacle-free environment.",
        setting: Setting::RealWorld { static_obstacles: 0, dynamic_obstacles: 0 },
        note: REAL_NOTE,
    },
    rows: &[
        re("a", true, 0.686, None, 33.29, 1.337),
        re("b", true, 1.115, None, 33.00, 2.186),
        re("c", true, 1.297, None, 32.02, 1.716),
    ],
};

/// `tab:real_test_info_one_static_obstacle`.
pub const REAL_ONE_STATIC: RealTable = RealTable {
    info: TableInfo {
        label: "tab:real_test_info_one_static_obstacle",
        caption: "Quantitative results of real-world UAV navigation experiments in the presence \
                  of one static obstacle.",
        setting: Setting::RealWorld { static_obstacles: 1, dynamic_obstacles: 0 },
        note: REAL_NOTE,
    },
    rows: &[
        re("a", true, 1.684, Some(0.464), 33.262, 4.313),
        re("b", true, 1.340, Some(0.413), 31.662, 4.434),
        re("c", true, 1.449, Some(0.508), 31.062, 5.009),
    ],
};

/// `tab:real_test_info_four_static_obstacle`.
pub const REAL_FOUR_STATIC: RealTable = RealTable {
    info: TableInfo {
        label: "tab:real_test_info_four_static_obstacle",
        caption: "Quantitative results of real-world UAV navigation experiments in the presence \
                  of four static obstacles.",
        setting: Setting::RealWorld { static_obstacles: 4, dynamic_obstacles: 0 },
        note: "Episode b collided (obstacle in the sensors' blind spot); the standard method \
               (no S-shape) was flown. The text gives 36-39 ms plan time, the table 40.841 ms \
               for episode b.",
    },
    rows: &[
        re("a", true, 1.302, Some(0.270), 36.00, 5.959),
        re("b", false, 1.410, Some(0.235), 40.841, 7.034),
        re("c", true, 1.817, Some(0.253), 38.98, 7.237),
    ],
};

/// `tab:real_test_info_one_dynamic_obstacle`.
pub const REAL_ONE_DYNAMIC: RealTable = RealTable {
    info: TableInfo {
        label: "tab:real_test_info_one_dynamic_obstacle",
        caption: "Quantitative results of real-world UAV navigation experiments in the presence \
                  of one dynamic obstacle.",
        setting: Setting::RealWorld { static_obstacles: 0, dynamic_obstacles: 1 },
        note: "The obstacle swings like a pendulum. No Goal column: all three reached the \
               target according to the text.",
    },
    rows: &[
        re("a", true, 1.336, Some(0.400), 38.39, 5.234),
        re("b", true, 0.900, Some(0.288), 42.48, 5.660),
        re("c", true, 1.393, Some(0.420), 32.96, 3.977),
    ],
};

/// The four real-world tables in the paper's order.
pub const REAL_TABLES: [&RealTable; 4] =
    [&REAL_NO_OBSTACLE, &REAL_ONE_STATIC, &REAL_FOUR_STATIC, &REAL_ONE_DYNAMIC];

/// Label, caption and setting of every results table transcribed here, in the paper's order.
pub fn all_tables() -> [&'static TableInfo; 17] {
    [
        &SIGMA_ABLATION.info,
        &RHO_ABLATION.info,
        &COVERAGE_ABLATION.info,
        &RESOLUTION_ABLATION.info,
        &REDUCTION_SIZE_ABLATION.info,
        &REDUCTION_OPERATOR_ABLATION.info,
        &REWARD_ABLATION.info,
        &ENV_TYPES_INFO,
        &ENV_COMPARISON_5.info,
        &ENV_COMPARISON_20.info,
        &SSHAPE_AMPLITUDE.info,
        &SSHAPE_FREQUENCY.info,
        &MODEL_EFFICIENCY.info,
        &REAL_NO_OBSTACLE.info,
        &REAL_ONE_STATIC.info,
        &REAL_FOUR_STATIC.info,
        &REAL_ONE_DYNAMIC.info,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use trinav_sim::SuiteSize;

    #[test]
    fn spec_success_rates_at_high_congestion() {
        let names = [
            "PPO-NoMap-NoSshape",
            "PPO-NoMap-WithSshape",
            "PPO-WithMap-NoSshape",
            "PPO-WithMap-WithSshape",
            "MPC",
        ];
        let success = |m: &str, size| {
            env_row(MethodId::from_paper_name(m).unwrap(), size, Level::High).unwrap().metrics.success_pct
        };
        let five: Vec<f64> = names.iter().map(|m| success(m, 5)).collect();
        assert_eq!(five, [79.0, 81.0, 88.0, 94.0, 90.0]);
        let twenty: Vec<f64> = names.iter().map(|m| success(m, 20)).collect();
        assert_eq!(twenty, [62.0, 62.0, 79.0, 83.0, 71.0]);
    }

    #[test]
    fn env_tables_are_complete_grids() {
        for size in [5, 20] {
            let rows = env_comparison(size);
            assert_eq!(rows.len(), 20);
            for level in Level::ALL {
                for method in MethodId::PAPER {
                    let n = rows.iter().filter(|r| r.level == level && r.method == method).count();
                    assert_eq!(n, 1, "{size} {level:?} {method:?}");
                }
            }
            for r in rows {
                // N/A clearance exactly where there are no obstacles.
                assert_eq!(r.metrics.clearance_m.is_none(), r.level == Level::None);
                assert_eq!(MethodId::from_paper_name(r.as_printed), Some(r.method));
            }
        }
        assert!(env_comparison(7).is_empty());
        assert_eq!(env_row(MethodId::Mpc, 7, Level::High), None);
    }

    #[test]
    fn pinned_cells() {
        let r = env_row(MethodId::PpoEnhanced, 5, Level::High).unwrap();
        assert_eq!(r.metrics.plan_time_ms, 158.62);
        assert_eq!(r.metrics.path_length_m, MeanStd { mean: 2.97, std: 0.98 });
        assert_eq!(r.metrics.smoothness, MeanStd { mean: 4.24, std: 2.55 });
        let r = env_row(MethodId::Mpc, 20, Level::Moderate).unwrap();
        assert_eq!(r.metrics.plan_time_ms, 29.42);
        assert_eq!(r.metrics.clearance_m, Some(MeanStd { mean: 1.71, std: 0.33 }));
        let success = |m, size, level| env_row(m, size, level).map(|r| r.metrics.success_pct);
        assert_eq!(success(MethodId::PpoNoMapSshape, 5, Level::Low), Some(93.0));
        assert_eq!(success(MethodId::PpoStandard, 20, Level::None), Some(100.0));
        assert_eq!(success(MethodId::PpoEnhanced, 20, Level::Moderate), Some(92.0));
    }

    #[test]
    fn ablation_tables_have_the_papers_rows() {
        assert_eq!(SIGMA_ABLATION.rows.len(), 3);
        assert_eq!(RHO_ABLATION.rows.len(), 3);
        assert_eq!(COVERAGE_ABLATION.rows.len(), 3);
        assert_eq!(RESOLUTION_ABLATION.rows.len(), 3);
        assert_eq!(REDUCTION_SIZE_ABLATION.rows.len(), 3);
        assert_eq!(REDUCTION_OPERATOR_ABLATION.rows.len(), 2);
        assert_eq!(REWARD_ABLATION.rows.len(), 4);
        assert_eq!(SSHAPE_AMPLITUDE.rows.len(), 3);
        assert_eq!(SSHAPE_FREQUENCY.rows.len(), 3);
        assert_eq!(SIGMA_ABLATION.rows[0].metrics.success_pct, 77.0);
        assert_eq!(RESOLUTION_ABLATION.rows[2].param, Resolution { n: 256, sigma: 32.0 });
        assert_eq!(RESOLUTION_ABLATION.rows[2].metrics.plan_time_ms, 193.03);
        assert_eq!(REDUCTION_SIZE_ABLATION.rows[2].metrics.success_pct, 67.0);
        assert_eq!(REWARD_ABLATION.rows[1].metrics.success_pct, 66.0);
        assert_eq!(SSHAPE_AMPLITUDE.rows[0].metrics.energy_j, Some(MeanStd { mean: 397.53, std: 39.06 }));
        assert_eq!(SSHAPE_FREQUENCY.rows[2].metrics.energy_j, Some(MeanStd { mean: 396.88, std: 34.73 }));
    }

    #[test]
    fn every_ablation_default_row_is_the_standard_method_at_20_moderate() {
        let reference = env_row(MethodId::PpoStandard, 20, Level::Moderate).unwrap().metrics;
        let defaults = [
            SIGMA_ABLATION.default_row().unwrap().metrics,
            RHO_ABLATION.default_row().unwrap().metrics,
            COVERAGE_ABLATION.default_row().unwrap().metrics,
            RESOLUTION_ABLATION.default_row().unwrap().metrics,
            REDUCTION_SIZE_ABLATION.default_row().unwrap().metrics,
            REDUCTION_OPERATOR_ABLATION.default_row().unwrap().metrics,
            REWARD_ABLATION.default_row().unwrap().metrics,
        ];
        for d in defaults {
            assert_eq!(d, reference);
        }
        assert_eq!(
            SSHAPE_AMPLITUDE.default_row().unwrap().metrics,
            SSHAPE_FREQUENCY.default_row().unwrap().metrics
        );
    }

    #[test]
    fn untyped_ablation_tables() {
        let all = ablation_tables();
        assert_eq!(all.len(), 9);
        let rows: Vec<usize> = all.iter().map(|t| t.rows.len()).collect();
        assert_eq!(rows, [3, 3, 3, 3, 3, 2, 4, 3, 3]);
        for t in &all {
            assert_eq!(t.rows.iter().filter(|r| r.is_default).count(), 1, "{}", t.info.label);
        }
        let cov = ablation_table("tab:grid_coverage_area_ablation").unwrap();
        assert_eq!(cov.rows[2].param_label, "4 × 4");
        assert_eq!(cov.rows[2].metrics.success_pct, 76.0);
        assert!(ablation_table("tab:nope").is_none());
    }

    #[test]
    fn model_table() {
        let m = MODEL_EFFICIENCY;
        assert_eq!(m.total_parameters, 17_283);
        assert_eq!(m.parameter_bytes_f32(), 69_132);
        let mib = m.parameter_bytes_f32() as f64 / (1u64 << 20) as f64;
        assert!((mib - m.model_size_mb).abs() < 5e-5);
        assert!((m.frequency_from_latency_hz() - 1234.57).abs() < 0.01);
    }

    #[test]
    fn real_tables() {
        for t in REAL_TABLES {
            assert_eq!(t.rows.len(), 3, "{}", t.info.label);
        }
        assert!(!REAL_FOUR_STATIC.rows[1].reached_goal);
        assert_eq!(REAL_ONE_DYNAMIC.rows[1].plan_time_ms, 42.48);
        assert!(REAL_NO_OBSTACLE.rows.iter().all(|r| r.clearance_m.is_none()));
    }

    #[test]
    fn labels_are_unique_and_scenario_counts_match_the_spec() {
        let infos = all_tables();
        let mut labels: Vec<&str> = infos.iter().map(|i| i.label).collect();
        let n = labels.len();
        labels.sort();
        labels.dedup();
        assert_eq!(labels.len(), n);
        let high20 = ENV_TYPES.iter().find(|r| r.size_m == 20 && r.level == Level::High).unwrap();
        assert_eq!((high20.static_obstacles, high20.dynamic_obstacles), (16, 16));
        // The simulator's suite generator uses the same counts.
        for r in ENV_TYPES {
            let size = if r.size_m == 5 { SuiteSize::S5 } else { SuiteSize::S20 };
            let (s, d) = r.level.counts(size);
            assert_eq!((s as u32, d as u32), (r.static_obstacles, r.dynamic_obstacles));
        }
    }
}
