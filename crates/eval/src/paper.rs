//! The paper's results tables as typed data, so `trinav reproduce` can print every number
//! of ours beside the paper's own.
//!
//! The numbers live in `crates/eval/data/paper.toml`, copied verbatim from the LaTeX source
//! (`shared/seed/000_*.txt`): a data file keeps a thousand literals out of the code, and
//! one row per line reads like the paper's table. The file is embedded in the binary and
//! parsed once, on first use; the unit tests parse it, so a malformed file fails the tests
//! rather than a run. Each table carries its LaTeX label, its caption and the setting it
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
use serde::Deserialize;
use std::sync::LazyLock;
use trinav_grid::Reduction;
use trinav_nav::reward::RewardConfig;
use trinav_sim::{Level, SuiteSize};

/// A mean and a standard deviation, as the paper prints `9.37 ± 1.20` (`[9.37, 1.20]` in
/// the data file).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(from = "[f64; 2]")]
pub struct MeanStd {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (over episodes).
    pub std: f64,
}

impl From<[f64; 2]> for MeanStd {
    fn from([mean, std]: [f64; 2]) -> Self {
        MeanStd { mean, std }
    }
}

/// The metric columns shared by the simulation tables.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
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

/// Where a table's numbers were measured.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Setting {
    /// Simulation (Webots, Crazyflie 2.1) in one suite cell with one method.
    Sim {
        /// World size.
        size: SuiteSize,
        /// Congestion level.
        level: Level,
        /// Method evaluated (all ablation rows vary one parameter of this method).
        method: MethodId,
    },
    /// Simulation, every method in every level of one world size.
    SimAllLevels {
        /// World size.
        size: SuiteSize,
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
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TableInfo {
    /// The LaTeX label, e.g. `tab:env_comparison_5`.
    pub label: String,
    /// The caption as printed (LaTeX math simplified to text).
    pub caption: String,
    /// Where the numbers were measured.
    pub setting: Setting,
    /// How we know the setting, and anything ambiguous about the table.
    pub note: String,
}

/// One row of an environment-comparison table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct EnvRow {
    /// Congestion level.
    pub level: Level,
    /// Method (normalised).
    pub method: MethodId,
    /// The method name exactly as printed in this row.
    pub as_printed: String,
    /// The row's numbers.
    #[serde(flatten)]
    pub metrics: Metrics,
}

/// An environment-comparison table: five methods x four levels.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct EnvTable {
    /// Label, caption, setting.
    #[serde(flatten)]
    pub info: TableInfo,
    /// World size.
    pub size: SuiteSize,
    /// 20 rows, level-major in the paper's order.
    pub rows: Vec<EnvRow>,
}

/// One row of `tab:env_types`: obstacle counts of a suite cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvTypeRow {
    /// World size.
    pub size: SuiteSize,
    /// Congestion level.
    pub level: Level,
    /// Number of static obstacles.
    pub static_obstacles: u32,
    /// Number of dynamic obstacles.
    pub dynamic_obstacles: u32,
}

/// `tab:env_types` in the data file: its label and caption, and its rows.
#[derive(Debug, Deserialize)]
struct EnvTypes {
    #[serde(flatten)]
    info: TableInfo,
    rows: Vec<EnvTypeRow>,
}

/// One row of an ablation table: the varied parameter and the row's numbers.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct AblationRow<P> {
    /// The parameter value, typed.
    pub param: P,
    /// The parameter as the paper prints it (first column), e.g. `2 × 2` or `(0.8)2π`.
    pub param_label: String,
    /// Whether this row is the paper's default configuration.
    pub is_default: bool,
    /// The row's numbers.
    #[serde(flatten)]
    pub metrics: Metrics,
}

/// An ablation table: one parameter varied, everything else at the paper's defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct AblationTable<P> {
    /// Label, caption, setting.
    #[serde(flatten)]
    pub info: TableInfo,
    /// Name of the varied parameter (with unit).
    pub param_name: String,
    /// The rows in the paper's order.
    pub rows: Vec<AblationRow<P>>,
}

impl<P> AblationTable<P> {
    /// The row marked as the paper's default configuration.
    pub fn default_row(&self) -> Option<&AblationRow<P>> {
        self.rows.iter().find(|r| r.is_default)
    }

    /// The rows without their typed parameter, for uniform printing.
    pub fn labelled_rows(&'static self) -> Vec<LabelledRow> {
        self.rows
            .iter()
            .map(|r| LabelledRow {
                param_label: &r.param_label,
                is_default: r.is_default,
                metrics: r.metrics,
            })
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
    LabelledTable { info: &t.info, param_name: &t.param_name, rows: t.labelled_rows() }
}

/// A grid resolution setting: `n` cells per side with the spread scaled alongside.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Cells per side.
    pub n: u32,
    /// Gaussian spread (cells).
    pub sigma: f64,
}

/// `tab:model_efficiency`: "Computational Resource Analysis of the Trained PPO Policy".
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct ModelEfficiency {
    /// Label, caption, setting.
    #[serde(flatten)]
    pub info: TableInfo,
    /// Network architecture as printed.
    pub architecture: String,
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

/// One real flight.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RealEpisode {
    /// Episode letter as printed (a, b, c).
    pub episode: String,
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
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RealTable {
    /// Label, caption, setting.
    #[serde(flatten)]
    pub info: TableInfo,
    /// The episodes.
    pub rows: Vec<RealEpisode>,
}

/// Every table of the data file, by its key there.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Paper {
    env_comparison_5: EnvTable,
    env_comparison_20: EnvTable,
    env_types: EnvTypes,
    sigma_ablation: AblationTable<f64>,
    rho_ablation: AblationTable<f64>,
    coverage_ablation: AblationTable<f64>,
    resolution_ablation: AblationTable<Resolution>,
    reduction_size_ablation: AblationTable<u32>,
    reduction_operator_ablation: AblationTable<Reduction>,
    reward_ablation: AblationTable<RewardConfig>,
    sshape_amplitude: AblationTable<f64>,
    sshape_frequency: AblationTable<f64>,
    model_efficiency: ModelEfficiency,
    real_no_obstacle: RealTable,
    real_one_static: RealTable,
    real_four_static: RealTable,
    real_one_dynamic: RealTable,
}

/// The paper's tables, parsed from the embedded data file on first use.
static PAPER: LazyLock<Paper> = LazyLock::new(|| {
    toml::from_str(include_str!("../data/paper.toml"))
        .unwrap_or_else(|e| panic!("crates/eval/data/paper.toml (embedded) is malformed: {e}"))
});

/// One table of [`PAPER`], as a static that dereferences to it.
type Table<T> = LazyLock<&'static T>;

/// `tab:env_comparison_5`: performance in the 5 x 5 m environments.
pub static ENV_COMPARISON_5: Table<EnvTable> = LazyLock::new(|| &PAPER.env_comparison_5);
/// `tab:env_comparison_20`: performance in the 20 x 20 m environments.
pub static ENV_COMPARISON_20: Table<EnvTable> = LazyLock::new(|| &PAPER.env_comparison_20);
/// Label and caption of [`ENV_TYPES`].
pub static ENV_TYPES_INFO: Table<TableInfo> = LazyLock::new(|| &PAPER.env_types.info);
/// `tab:env_types`: "Test environments with increasing levels of congestion used for
/// evaluation."
pub static ENV_TYPES: Table<[EnvTypeRow]> = LazyLock::new(|| &PAPER.env_types.rows);
/// `tab:sigma_ablation`: Gaussian spread sigma (cells).
pub static SIGMA_ABLATION: Table<AblationTable<f64>> = LazyLock::new(|| &PAPER.sigma_ablation);
/// `tab:lambda_ablation`: forgetting factor rho.
pub static RHO_ABLATION: Table<AblationTable<f64>> = LazyLock::new(|| &PAPER.rho_ablation);
/// `tab:grid_coverage_area_ablation`: side of the square area the grid covers (m).
pub static COVERAGE_ABLATION: Table<AblationTable<f64>> = LazyLock::new(|| &PAPER.coverage_ablation);
/// `tab:grid_ablation`: grid resolution n (with sigma scaled as n / 8).
pub static RESOLUTION_ABLATION: Table<AblationTable<Resolution>> =
    LazyLock::new(|| &PAPER.resolution_ablation);
/// `tab:grid_reduction_ablation`: side m of the down-scaled grid g (m x m features).
pub static REDUCTION_SIZE_ABLATION: Table<AblationTable<u32>> =
    LazyLock::new(|| &PAPER.reduction_size_ablation);
/// `tab:reduction_method_ablation`: block-reduction operator from G to g.
pub static REDUCTION_OPERATOR_ABLATION: Table<AblationTable<Reduction>> =
    LazyLock::new(|| &PAPER.reduction_operator_ablation);
/// `tab:reward_coeff`: reward coefficients c1 (goal), c2 (heading), c3 (grid map); the
/// other fields of each row's configuration are the defaults.
pub static REWARD_ABLATION: Table<AblationTable<RewardConfig>> = LazyLock::new(|| &PAPER.reward_ablation);
/// `tab:energy_comparison_A`: S-shape amplitude A (rad/s peak factor; omega = 0.8 * 2 pi).
pub static SSHAPE_AMPLITUDE: Table<AblationTable<f64>> = LazyLock::new(|| &PAPER.sshape_amplitude);
/// `tab:energy_comparison_w`: S-shape angular frequency omega (rad/s; A = 0.5). The typed
/// parameter is omega in rad/s; the label gives the paper's `(k)2π` form.
pub static SSHAPE_FREQUENCY: Table<AblationTable<f64>> = LazyLock::new(|| &PAPER.sshape_frequency);
/// The paper's model-efficiency table.
pub static MODEL_EFFICIENCY: Table<ModelEfficiency> = LazyLock::new(|| &PAPER.model_efficiency);
/// `tab:real_test_info_no_obstacle`.
pub static REAL_NO_OBSTACLE: Table<RealTable> = LazyLock::new(|| &PAPER.real_no_obstacle);
/// `tab:real_test_info_one_static_obstacle`.
pub static REAL_ONE_STATIC: Table<RealTable> = LazyLock::new(|| &PAPER.real_one_static);
/// `tab:real_test_info_four_static_obstacle`.
pub static REAL_FOUR_STATIC: Table<RealTable> = LazyLock::new(|| &PAPER.real_four_static);
/// `tab:real_test_info_one_dynamic_obstacle`.
pub static REAL_ONE_DYNAMIC: Table<RealTable> = LazyLock::new(|| &PAPER.real_one_dynamic);

/// The setting of every grid-map and reward ablation: "The tests were conducted in a
/// 20 x 20 m² environment under moderate obstacle density conditions" (Sec. "Ablation
/// Study for Grid Map"); the method is the standard one (PPO-WithMap-NoSshape): the
/// default rows equal that method's 20 x 20 moderate row of `tab:env_comparison_20`.
pub static ABLATION_SETTING: LazyLock<Setting> = LazyLock::new(|| PAPER.sigma_ablation.info.setting);

/// The setting of both S-shape tables: "high-congestion 20 x 20 m² environments" with the
/// enhanced method (A = 0 is "the standard method without S-shape movement").
pub static SSHAPE_SETTING: LazyLock<Setting> = LazyLock::new(|| PAPER.sshape_amplitude.info.setting);

/// The environment-comparison table of a world size.
pub fn env_table(size: SuiteSize) -> &'static EnvTable {
    match size {
        SuiteSize::S5 => &PAPER.env_comparison_5,
        SuiteSize::S20 => &PAPER.env_comparison_20,
    }
}

/// The 20 rows of the environment comparison of a world size.
pub fn env_comparison(size: SuiteSize) -> &'static [EnvRow] {
    &env_table(size).rows
}

/// One row of the environment comparison.
pub fn env_row(method: MethodId, size: SuiteSize, level: Level) -> Option<&'static EnvRow> {
    env_comparison(size).iter().find(|r| r.method == method && r.level == level)
}

/// The nine ablation tables (six grid, reward, S-shape A and omega) in the paper's order,
/// untyped, for printing beside our results.
pub fn ablation_tables() -> Vec<LabelledTable> {
    let p: &'static Paper = &PAPER;
    vec![
        labelled(&p.sigma_ablation),
        labelled(&p.rho_ablation),
        labelled(&p.coverage_ablation),
        labelled(&p.resolution_ablation),
        labelled(&p.reduction_size_ablation),
        labelled(&p.reduction_operator_ablation),
        labelled(&p.reward_ablation),
        labelled(&p.sshape_amplitude),
        labelled(&p.sshape_frequency),
    ]
}

/// One ablation table by its LaTeX label, e.g. `tab:sigma_ablation`.
pub fn ablation_table(label: &str) -> Option<LabelledTable> {
    ablation_tables().into_iter().find(|t| t.info.label == label)
}

/// The four real-world tables in the paper's order.
pub static REAL_TABLES: LazyLock<[&'static RealTable; 4]> = LazyLock::new(|| {
    let p: &'static Paper = &PAPER;
    [&p.real_no_obstacle, &p.real_one_static, &p.real_four_static, &p.real_one_dynamic]
});

/// Label, caption and setting of every results table transcribed here, in the paper's order.
pub fn all_tables() -> [&'static TableInfo; 17] {
    let p: &'static Paper = &PAPER;
    [
        &p.sigma_ablation.info,
        &p.rho_ablation.info,
        &p.coverage_ablation.info,
        &p.resolution_ablation.info,
        &p.reduction_size_ablation.info,
        &p.reduction_operator_ablation.info,
        &p.reward_ablation.info,
        &p.env_types.info,
        &p.env_comparison_5.info,
        &p.env_comparison_20.info,
        &p.sshape_amplitude.info,
        &p.sshape_frequency.info,
        &p.model_efficiency.info,
        &p.real_no_obstacle.info,
        &p.real_one_static.info,
        &p.real_four_static.info,
        &p.real_one_dynamic.info,
    ]
}
