//! Unit tests of Algorithm 1 (marks), extraction and configuration.
mod common;

use common::*;
use core::f64::consts::{FRAC_PI_2, PI};
use trinav_grid::*;

fn cfg(mode: GridMode) -> GridConfig {
    GridConfig { mode, ..GridConfig::default() }
}

const MODES: [GridMode; 2] = [GridMode::Faithful, GridMode::Fast];

fn grid_of(map: &mut GridMap) -> Vec<f32> {
    let n = map.config().n;
    let mut g = vec![0.0; n * n];
    map.full_grid(&mut g);
    g
}

#[test]
fn each_beam_marks_its_cell_for_any_heading() {
    // n = 128 over 2 m: f = 64 cells/m, robot at (64, 64). A hit 0.5 m ahead is cell
    // (96, 64); left (+pi/2) is (64, 96); right (-pi/2) is (64, 32): heading-aligned grid.
    for mode in MODES {
        for yaw in [0.0, FRAC_PI_2, -2.0, PI, 0.3] {
            for (k, want) in [(0usize, (96usize, 64usize)), (1, (64, 96)), (2, (64, 32))] {
                let mut map = GridMap::new(cfg(mode)).unwrap();
                map.reset(1.0, -2.0, yaw);
                let mut r = [None; 3];
                r[k] = Some(0.5);
                map.step(1.0, -2.0, yaw, &beams(r), None);
                let g = grid_of(&mut map);
                let (i, j) = argmax(&g, 128);
                let tol = if mode == GridMode::Faithful { 0 } else { 1 };
                assert!(
                    i.abs_diff(want.0) <= tol && j.abs_diff(want.1) <= tol,
                    "{mode:?} yaw {yaw} beam {k}: argmax {:?}, want {want:?}",
                    (i, j)
                );
                assert!((g[i * 128 + j] - 1.0).abs() < 2e-3, "peak {}", g[i * 128 + j]);
                let s = map.stats();
                assert!((s.max - 1.0).abs() < 2e-3);
                let want_body = ((want.0 as f64 + 0.5 - 64.0) / 64.0, (want.1 as f64 + 0.5 - 64.0) / 64.0);
                assert!((s.argmax_body.0 - want_body.0).abs() <= 1.5 / 64.0, "{:?}", s.argmax_body);
                assert!((s.argmax_body.1 - want_body.1).abs() <= 1.5 / 64.0, "{:?}", s.argmax_body);
            }
        }
    }
}

#[test]
fn mount_offset_moves_the_mark() {
    let mut map = GridMap::new(GridConfig::default()).unwrap();
    map.reset(0.0, 0.0, 0.0);
    let b = BeamSample { angle: 0.0, mount_x: 0.25, mount_y: 0.125, range: Some(0.25) };
    map.step(0.0, 0.0, 0.0, &[b], None);
    let g = grid_of(&mut map);
    assert_eq!(argmax(&g, 128), (96, 72));
}

#[test]
fn target_is_a_valley_and_obstacles_are_hills() {
    for mode in MODES {
        let mut map = GridMap::new(cfg(mode)).unwrap();
        let yaw = 0.7;
        map.reset(0.0, 0.0, yaw);
        // Target 0.5 m to the left of the robot in the world.
        let t = (0.5 * (yaw + FRAC_PI_2).cos(), 0.5 * (yaw + FRAC_PI_2).sin());
        map.step(0.0, 0.0, yaw, &beams([Some(0.6), None, None]), Some(t));
        let g = grid_of(&mut map);
        let (i, j) = argmin(&g, 128);
        assert!(i.abs_diff(64) <= 1 && j.abs_diff(96) <= 1, "{mode:?} valley at {:?}", (i, j));
        assert!(g[i * 128 + j] < -0.99);
        let (i, j) = argmax(&g, 128);
        assert!(i.abs_diff(102) <= 1 && j.abs_diff(64) <= 1, "{mode:?} hill at {:?}", (i, j));
        let s = map.stats();
        assert!(s.min < -0.99 && s.max > 0.99);
        assert!(g.iter().all(|v| (-1.0..=1.0).contains(v)));
    }
}

#[test]
fn marks_outside_the_grid_are_skipped() {
    for mode in MODES {
        let mut map = GridMap::new(cfg(mode)).unwrap();
        map.reset(0.0, 0.0, 0.0);
        // 1.0 m is exactly the far edge (u = 128, outside [0, 128)); 2.5 m well outside.
        map.step(0.0, 0.0, 0.0, &beams([Some(1.0), Some(2.5), None]), Some((-3.0, 0.0)));
        let g = grid_of(&mut map);
        assert!(g.iter().all(|&v| v == 0.0), "{mode:?}");
        assert!(map.features().iter().all(|&v| v == 0.0));
        let s = map.stats();
        assert_eq!((s.min, s.max), (0.0, 0.0));
        // Just inside the near edge along -x (behind): 0.99 m behind is cell 0.
        map.step(0.0, 0.0, 0.0, &[], Some((-0.99, 0.0)));
        assert!(map.stats().min < -0.99, "{mode:?}");
    }
}

#[test]
fn feature_order_is_row_major_with_rows_along_body_x() {
    // 8 x 8 blocks of 16 cells: front mark in block (6, 4) = index 52, left in (4, 6) = 38,
    // right in (4, 2) = 34.
    for mode in MODES {
        for (k, idx) in [(0usize, 52usize), (1, 38), (2, 4 * 8 + 2)] {
            let c = GridConfig { sigma_cells: 2.0, reduction: Reduction::Max, mode, ..GridConfig::default() };
            let mut map = GridMap::new(c).unwrap();
            map.reset(0.0, 0.0, 1.0);
            let mut r = [None; 3];
            r[k] = Some(0.5);
            // Mount (0.1, 0.1) m keeps the marks off block boundaries: front (102, 70),
            // left (70, 102), right (70, 38).
            let mut b = beams(r);
            b.iter_mut().for_each(|b| (b.mount_x, b.mount_y) = (0.1, 0.1));
            map.step(0.0, 0.0, 1.0, &b, None);
            let f = map.features();
            let best = f.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap().0;
            assert_eq!(best, idx, "{mode:?} beam {k}");
        }
    }
}

#[test]
fn block_reduction_mean_and_max_match_the_full_grid() {
    for reduction in [Reduction::Mean, Reduction::Max] {
        let c = GridConfig { reduction, reduce_to: 4, ..GridConfig::default() };
        let mut map = GridMap::new(c).unwrap();
        map.reset(0.0, 0.0, 0.0);
        map.step(0.0, 0.0, 0.0, &beams([Some(0.5), Some(0.3), None]), Some((0.2, -0.4)));
        let g = grid_of(&mut map);
        let b = 32;
        for bi in 0..4 {
            for bj in 0..4 {
                let cells = (0..b).flat_map(|di| (0..b).map(move |dj| (bi * b + di) * 128 + bj * b + dj));
                let want = match reduction {
                    Reduction::Mean => cells.map(|k| g[k] as f64).sum::<f64>() / (b * b) as f64,
                    Reduction::Max => cells.map(|k| g[k] as f64).fold(f64::NEG_INFINITY, f64::max),
                };
                let got = map.features()[bi * 4 + bj] as f64;
                assert!((got - want).abs() < 1e-5, "{reduction:?} block ({bi},{bj}): {got} vs {want}");
            }
        }
    }
}

#[test]
fn truncation_cuts_the_mark() {
    let c = GridConfig { sigma_cells: 4.0, truncate_sigmas: 2.0, ..GridConfig::default() };
    let mut map = GridMap::new(c).unwrap();
    map.reset(0.0, 0.0, 0.0);
    map.step(0.0, 0.0, 0.0, &beams([None, Some(0.0), None]), None);
    let g = grid_of(&mut map);
    for i in 0..128usize {
        for j in 0..128usize {
            let d2 = (i as f64 - 64.0).powi(2) + (j as f64 - 64.0).powi(2);
            let v = g[i * 128 + j] as f64;
            if d2 > 64.0 {
                assert_eq!(v, 0.0);
            } else {
                assert!((v - (-d2 / 32.0).exp()).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn sum_clamped_saturates_at_one_and_max_does_not_add() {
    for (agg, want) in [(Aggregation::Max, 1.0f32), (Aggregation::SumClamped, 1.0)] {
        let c = GridConfig { aggregation: agg, ..GridConfig::default() };
        let mut map = GridMap::new(c).unwrap();
        map.reset(0.0, 0.0, 0.0);
        // Two beams hitting near the same spot.
        let b = [
            BeamSample { angle: 0.0, mount_x: 0.0, mount_y: 0.0, range: Some(0.5) },
            BeamSample { angle: 0.0, mount_x: 0.0, mount_y: 0.05, range: Some(0.5) },
        ];
        map.step(0.0, 0.0, 0.0, &b, None);
        let g = grid_of(&mut map);
        let mx = g.iter().cloned().fold(f32::MIN, f32::max);
        assert!((mx - want).abs() < 1e-6, "{agg:?}: {mx}");
        // Between the two marks, sum exceeds max.
        let mid = g[96 * 128 + 66];
        if agg == Aggregation::SumClamped {
            assert_eq!(mid, 1.0);
        } else {
            assert!(mid < 1.0);
        }
    }
}

#[test]
fn config_errors_name_the_field() {
    let bad = [
        (GridConfig { n: 1, ..Default::default() }, "n"),
        (GridConfig { coverage_m: 0.0, ..Default::default() }, "coverage_m"),
        (GridConfig { sigma_cells: -1.0, ..Default::default() }, "sigma_cells"),
        (GridConfig { rho: 1.0, ..Default::default() }, "rho"),
        (GridConfig { rho: 0.0, ..Default::default() }, "rho"),
        (GridConfig { truncate_sigmas: f64::NAN, ..Default::default() }, "truncate_sigmas"),
        (GridConfig { reduce_to: 7, ..Default::default() }, "reduce_to"),
        (GridConfig { reduce_to: 0, ..Default::default() }, "reduce_to"),
        (GridConfig { fast_sample_stride: 3, ..Default::default() }, "fast_sample_stride"),
    ];
    for (c, field) in bad {
        let e = GridMap::new(c).unwrap_err();
        assert_eq!(e.field, field);
        assert!(e.to_string().contains(field));
    }
    assert!(GridMap::new(GridConfig::default()).is_ok());
}

#[test]
fn config_toml_defaults_partial_and_unknown_fields() {
    let d = GridConfig::from_toml_str("").unwrap();
    assert_eq!(d, GridConfig::default());
    assert_eq!((d.n, d.coverage_m, d.sigma_cells, d.rho, d.reduce_to), (128, 2.0, 16.0, 0.95, 8));
    let c = GridConfig::from_toml_str(
        "n = 32\nsigma_cells = 4.0\naggregation = \"sum-clamped\"\nmode = \"fast\"\nreduction = \"max\"",
    )
    .unwrap();
    assert_eq!(
        (c.n, c.aggregation, c.mode, c.reduction),
        (32, Aggregation::SumClamped, GridMode::Fast, Reduction::Max)
    );
    let e = GridConfig::from_toml_str("sigma = 3.0").unwrap_err();
    assert!(e.message.contains("sigma"), "{e}");
    let e = GridConfig::from_toml_str("rho = 1.5").unwrap_err();
    assert_eq!(e.field, "rho");
}

#[test]
fn memory_is_as_documented() {
    let m = GridMap::new(GridConfig::default()).unwrap();
    assert_eq!(m.memory_bytes() / 1000, 135 + (97 * 4 + 64 * 4 + 49 * 8) / 1000);
    let f = GridMap::new(GridConfig { mode: GridMode::Fast, ..Default::default() }).unwrap();
    assert!(f.memory_bytes() < 160_000, "{}", f.memory_bytes());
}

/// An obstacle hill 0.3 m from the target: `min` replaces it by the valley's tail,
/// `strongest` keeps it (and both put the same valley at the target).
#[test]
fn target_combine_min_erases_nearby_hills_strongest_keeps_them() {
    for mode in MODES {
        let mut out = Vec::new();
        for tc in [TargetCombine::Min, TargetCombine::Strongest] {
            let mut map = GridMap::new(GridConfig { target_combine: tc, ..cfg(mode) }).unwrap();
            map.reset(0.0, 0.0, 0.0);
            // Hit 0.6 m ahead; target 0.6 m ahead and 0.3 m to the left.
            map.step(0.0, 0.0, 0.0, &beams([Some(0.6), None, None]), Some((0.6, 0.3)));
            let g = grid_of(&mut map);
            let hill = g[(64 + 38) * 128 + 64];
            let valley = g[(64 + 38) * 128 + 64 + 19];
            out.push((hill, valley));
        }
        let ((hill_min, valley_min), (hill_strong, valley_strong)) = (out[0], out[1]);
        assert!(hill_min < 0.0, "{mode:?}: min keeps {hill_min} at the hit");
        assert!(hill_strong > 0.9, "{mode:?}: strongest lost the hill ({hill_strong})");
        assert!(valley_min < -0.9 && valley_strong < -0.9, "{mode:?}: {valley_min} {valley_strong}");
    }
}

/// `target_combine = "none"`: the same step leaves no valley anywhere (nothing negative),
/// and the obstacle hill is exactly what `strongest` keeps.
#[test]
fn target_combine_none_marks_no_target() {
    for mode in MODES {
        let run = |tc| {
            let mut map = GridMap::new(GridConfig { target_combine: tc, ..cfg(mode) }).unwrap();
            map.reset(0.0, 0.0, 0.0);
            map.step(0.0, 0.0, 0.0, &beams([Some(0.6), None, None]), Some((0.6, 0.3)));
            grid_of(&mut map)
        };
        let none = run(TargetCombine::None);
        let strong = run(TargetCombine::Strongest);
        assert!(none.iter().all(|&v| v >= 0.0), "{mode:?}: a negative cell without a target mark");
        let hill = (64 + 38) * 128 + 64;
        assert_eq!(none[hill], strong[hill]);
        assert_eq!(
            GridConfig::from_toml_str("target_combine = \"none\"").unwrap().target_combine,
            TargetCombine::None
        );
    }
}

/// `target_sigma_cells`: a narrower valley (4 cells, cut at 12) leaves the hill 19 cells
/// away intact under the min rule, and keeps the valley's floor at the target.
#[test]
fn a_narrow_target_mark_leaves_nearby_hills() {
    for mode in MODES {
        let mut map = GridMap::new(GridConfig { target_sigma_cells: Some(4.0), ..cfg(mode) }).unwrap();
        map.reset(0.0, 0.0, 0.0);
        map.step(0.0, 0.0, 0.0, &beams([Some(0.6), None, None]), Some((0.6, 0.3)));
        let g = grid_of(&mut map);
        let hill = g[(64 + 38) * 128 + 64];
        let valley = g[(64 + 38) * 128 + 64 + 19];
        assert!(hill > 0.9, "{mode:?}: hill {hill}");
        assert!(valley < -0.9, "{mode:?}: valley {valley}");
        // Narrower: 8 cells beside the target the sigma-16 valley is still below -0.8.
        assert!(g[(64 + 38) * 128 + 64 + 19 + 8] > -0.2, "{mode:?}");
    }
    for bad in [0.0, -1.0, 17.0, f64::NAN] {
        let e = GridMap::new(GridConfig { target_sigma_cells: Some(bad), ..Default::default() }).unwrap_err();
        assert_eq!(e.field, "target_sigma_cells");
    }
    let same = GridMap::new(GridConfig { target_sigma_cells: Some(16.0), ..Default::default() }).unwrap();
    assert_eq!(same.memory_bytes(), GridMap::new(GridConfig::default()).unwrap().memory_bytes());
}
