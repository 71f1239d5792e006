//! The paper's tables as the data file gives them: values read off the LaTeX source,
//! the shape of every table, and the identities between tables that the paper's text
//! relies on.

use trinav_eval::method::MethodId;
use trinav_eval::paper::*;
use trinav_grid::Reduction;
use trinav_nav::reward::RewardConfig;
use trinav_sim::{Level, SuiteSize};

/// Values read off the paper's LaTeX tables, against what the data file gives, to the
/// bit: one per kind of table and column.
#[test]
fn the_data_file_holds_the_papers_values() {
    let r = env_row(MethodId::PpoNoMap, SuiteSize::S5, Level::None).unwrap();
    assert_eq!((r.metrics.success_pct, r.metrics.plan_time_ms), (100.0, 101.84));
    assert_eq!(r.metrics.path_length_m, MeanStd { mean: 2.59, std: 0.48 });
    assert_eq!(r.metrics.clearance_m, None);
    let r = env_row(MethodId::PpoNoMapSshape, SuiteSize::S5, Level::High).unwrap();
    assert_eq!(r.as_printed, "PPO-NoGrid-WithSshape");
    assert_eq!(r.metrics.clearance_m, Some(MeanStd { mean: 1.10, std: 0.05 }));
    let r = env_row(MethodId::Mpc, SuiteSize::S20, Level::High).unwrap();
    assert_eq!(r.metrics.smoothness, MeanStd { mean: 3.67, std: 1.90 });
    assert_eq!(r.metrics.energy_j, None);
    assert_eq!(
        ENV_TYPES[5],
        EnvTypeRow { size: SuiteSize::S20, level: Level::Low, static_obstacles: 4, dynamic_obstacles: 4 }
    );
    assert_eq!(RHO_ABLATION.rows[1].param, 0.5);
    assert_eq!(RHO_ABLATION.rows[1].metrics.plan_time_ms, 81.04);
    assert_eq!(COVERAGE_ABLATION.rows[0].metrics.smoothness, MeanStd { mean: 3.42, std: 1.44 });
    assert_eq!(RESOLUTION_ABLATION.rows[0].param, Resolution { n: 32, sigma: 4.0 });
    assert_eq!(REDUCTION_SIZE_ABLATION.rows[0].metrics.smoothness.mean, 10.87);
    assert_eq!(REDUCTION_OPERATOR_ABLATION.rows[0].param, Reduction::Max);
    assert_eq!(REDUCTION_OPERATOR_ABLATION.default_row().unwrap().param, Reduction::Mean);
    let c = REWARD_ABLATION.rows[0].param;
    assert_eq!((c.c1, c.c2, c.c3), (0.1, 0.1, 0.8));
    // Only the coefficients are the paper's; the rest of the configuration is default.
    assert_eq!(RewardConfig { c1: 0.1, c2: 0.1, c3: 0.8, ..RewardConfig::default() }, c);
    assert_eq!(REWARD_ABLATION.rows[0].metrics.path_length_m, MeanStd { mean: 10.02, std: 1.03 });
    assert_eq!(SSHAPE_AMPLITUDE.rows[2].metrics.energy_j, Some(MeanStd { mean: 401.77, std: 42.14 }));
    let tau = std::f64::consts::TAU;
    let omegas: Vec<u64> = SSHAPE_FREQUENCY.rows.iter().map(|r| r.param.to_bits()).collect();
    assert_eq!(omegas, [0.1 * tau, 0.8 * tau, 1.6 * tau].map(f64::to_bits));
    assert_eq!(SSHAPE_FREQUENCY.rows[1].param_label, "(0.8)2π");
    assert_eq!(MODEL_EFFICIENCY.max_control_frequency_hz, 1238.3);
    assert_eq!(MODEL_EFFICIENCY.architecture, "MLP [64, 64]");
    let b = &REAL_FOUR_STATIC.rows[1];
    assert_eq!(
        (b.path_length_m, b.clearance_m, b.plan_time_ms, b.smoothness),
        (1.410, Some(0.235), 40.841, 7.034)
    );
    assert_eq!(REAL_ONE_STATIC.rows[0].clearance_m, Some(0.464));
    assert_eq!(
        *ABLATION_SETTING,
        Setting::Sim { size: SuiteSize::S20, level: Level::Moderate, method: MethodId::PpoStandard }
    );
    assert_eq!(
        *SSHAPE_SETTING,
        Setting::Sim { size: SuiteSize::S20, level: Level::High, method: MethodId::PpoEnhanced }
    );
}

#[test]
fn settings_and_energy_columns_are_where_the_paper_has_them() {
    let grid_and_reward = [
        &SIGMA_ABLATION.info,
        &RHO_ABLATION.info,
        &COVERAGE_ABLATION.info,
        &RESOLUTION_ABLATION.info,
        &REDUCTION_SIZE_ABLATION.info,
        &REDUCTION_OPERATOR_ABLATION.info,
        &REWARD_ABLATION.info,
    ];
    for i in grid_and_reward {
        assert_eq!(i.setting, *ABLATION_SETTING, "{}", i.label);
    }
    assert_eq!(SSHAPE_FREQUENCY.info.setting, *SSHAPE_SETTING);
    // Energy is a column of the S-shape tables only (an optional field: a misspelt key
    // in the data file would read as "not reported").
    for t in ablation_tables() {
        let sshape = t.info.setting == *SSHAPE_SETTING;
        assert!(t.rows.iter().all(|r| r.metrics.energy_j.is_some() == sshape), "{}", t.info.label);
    }
    for size in SuiteSize::ALL {
        assert!(env_comparison(size).iter().all(|r| r.metrics.energy_j.is_none()));
    }
    for t in REAL_TABLES.iter() {
        let obstacles =
            !matches!(t.info.setting, Setting::RealWorld { static_obstacles: 0, dynamic_obstacles: 0 });
        assert!(t.rows.iter().all(|r| r.clearance_m.is_some() == obstacles), "{}", t.info.label);
    }
}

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
    let five: Vec<f64> = names.iter().map(|m| success(m, SuiteSize::S5)).collect();
    assert_eq!(five, [79.0, 81.0, 88.0, 94.0, 90.0]);
    let twenty: Vec<f64> = names.iter().map(|m| success(m, SuiteSize::S20)).collect();
    assert_eq!(twenty, [62.0, 62.0, 79.0, 83.0, 71.0]);
}

#[test]
fn env_tables_are_complete_grids() {
    for size in SuiteSize::ALL {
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
            assert_eq!(MethodId::from_paper_name(&r.as_printed), Some(r.method));
        }
    }
}

#[test]
fn pinned_cells() {
    let r = env_row(MethodId::PpoEnhanced, SuiteSize::S5, Level::High).unwrap();
    assert_eq!(r.metrics.plan_time_ms, 158.62);
    assert_eq!(r.metrics.path_length_m, MeanStd { mean: 2.97, std: 0.98 });
    assert_eq!(r.metrics.smoothness, MeanStd { mean: 4.24, std: 2.55 });
    let r = env_row(MethodId::Mpc, SuiteSize::S20, Level::Moderate).unwrap();
    assert_eq!(r.metrics.plan_time_ms, 29.42);
    assert_eq!(r.metrics.clearance_m, Some(MeanStd { mean: 1.71, std: 0.33 }));
    let success = |m, size, level| env_row(m, size, level).map(|r| r.metrics.success_pct);
    assert_eq!(success(MethodId::PpoNoMapSshape, SuiteSize::S5, Level::Low), Some(93.0));
    assert_eq!(success(MethodId::PpoStandard, SuiteSize::S20, Level::None), Some(100.0));
    assert_eq!(success(MethodId::PpoEnhanced, SuiteSize::S20, Level::Moderate), Some(92.0));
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
    let reference = env_row(MethodId::PpoStandard, SuiteSize::S20, Level::Moderate).unwrap().metrics;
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
    let m = &*MODEL_EFFICIENCY;
    assert_eq!(m.total_parameters, 17_283);
    assert_eq!(m.parameter_bytes_f32(), 69_132);
    let mib = m.parameter_bytes_f32() as f64 / (1u64 << 20) as f64;
    assert!((mib - m.model_size_mb).abs() < 5e-5);
    assert!((m.frequency_from_latency_hz() - 1234.57).abs() < 0.01);
}

#[test]
fn real_tables() {
    for t in *REAL_TABLES {
        assert_eq!(t.rows.len(), 3, "{}", t.info.label);
    }
    assert!(!REAL_FOUR_STATIC.rows[1].reached_goal);
    assert_eq!(REAL_ONE_DYNAMIC.rows[1].plan_time_ms, 42.48);
    assert!(REAL_NO_OBSTACLE.rows.iter().all(|r| r.clearance_m.is_none()));
}

#[test]
fn labels_are_unique_and_scenario_counts_match_the_spec() {
    let infos = all_tables();
    let mut labels: Vec<&str> = infos.iter().map(|i| i.label.as_str()).collect();
    let n = labels.len();
    labels.sort();
    labels.dedup();
    assert_eq!(labels.len(), n);
    let high20 = ENV_TYPES.iter().find(|r| r.size == SuiteSize::S20 && r.level == Level::High).unwrap();
    assert_eq!((high20.static_obstacles, high20.dynamic_obstacles), (16, 16));
    // The simulator's suite generator uses the same counts.
    for r in ENV_TYPES.iter() {
        let (s, d) = r.level.counts(r.size);
        assert_eq!((s as u32, d as u32), (r.static_obstacles, r.dynamic_obstacles));
    }
}
