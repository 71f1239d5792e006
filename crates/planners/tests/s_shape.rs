//! S-shape wrapper (SPEC section 8): command values, clipping, pass-through.

use std::f64::consts::PI;
use trinav_core::{Beam, ConstantPlanner, Planner, PlannerInput, Pose2, Vec2};
use trinav_planners::{SShape, SShapeConfig};

fn input_at<'a>(t: f64, ranges: &'a [Option<f64>], beams: &'a [Beam]) -> PlannerInput<'a> {
    PlannerInput {
        t,
        step: (t / 0.1).round() as usize,
        pose: Pose2::new(0.0, 0.0, 0.0),
        ranges,
        beams,
        max_range: 4.0,
        target: Vec2::new(2.0, 0.0),
        speed: 0.5,
        r_min: -1.0,
        r_max: 1.0,
        dt: 0.1,
        oracle: None,
    }
}

#[test]
fn defaults_are_the_papers_and_clip() {
    let cfg = SShapeConfig::default();
    assert_eq!(cfg.epsilon, 0.1);
    assert_eq!(cfg.amplitude, 0.5);
    assert!((cfg.omega - 0.8 * 2.0 * PI).abs() < 1e-15);
    // A w = 2.51 rad/s > r_max = 1: clipping is active with the defaults.
    assert!((cfg.peak_rate() - 2.513_274_122_871_834_6).abs() < 1e-12);
    assert!(cfg.peak_rate() > 1.0);
}

#[test]
fn small_inner_command_is_replaced_by_the_clipped_sweep() {
    let beams = Beam::default_three();
    let ranges = [None, None, None];
    let cfg = SShapeConfig::default();
    let w = cfg.omega;
    let mut p = SShape::new(cfg, ConstantPlanner(0.05)).unwrap();
    // t = 0: A w cos 0 = 2.51, clipped to r_max.
    assert_eq!(p.plan(&input_at(0.0, &ranges, &beams)), 1.0);
    assert!(p.last_was_sweep());
    // Half a period later: -2.51, clipped to r_min.
    assert_eq!(p.plan(&input_at(PI / w, &ranges, &beams)), -1.0);
    // Where |A w cos(w t)| < 1 the value is exact: w t = acos(0.2) gives 0.5 w * 0.2.
    let t = 0.2f64.acos() / w;
    let r = p.plan(&input_at(t, &ranges, &beams));
    assert!((r - 0.5 * w * 0.2).abs() < 1e-12, "{r}");
    assert!(r.abs() < 1.0);
    // Every sampled command lies in the bounds.
    for k in 0..200 {
        let r = p.plan(&input_at(k as f64 * 0.1, &ranges, &beams));
        assert!((-1.0..=1.0).contains(&r));
    }
}

#[test]
fn large_inner_command_passes_through() {
    let beams = Beam::default_three();
    let ranges = [None, None, None];
    for c in [0.1, -0.1, 0.5, -0.9, 1.0] {
        let mut p = SShape::new(SShapeConfig::default(), ConstantPlanner(c)).unwrap();
        assert_eq!(p.plan(&input_at(0.3, &ranges, &beams)), c);
        assert!(!p.last_was_sweep());
    }
    // Negative small commands are replaced too (|r| < epsilon).
    let mut p = SShape::new(SShapeConfig::default(), ConstantPlanner(-0.099)).unwrap();
    assert_eq!(p.plan(&input_at(0.0, &ranges, &beams)), 1.0);
}

#[test]
fn amplitude_within_bounds_is_not_clipped() {
    let beams = Beam::default_three();
    let ranges = [None, None, None];
    let cfg = SShapeConfig { amplitude: 0.1, ..SShapeConfig::default() };
    let mut p = SShape::new(cfg, ConstantPlanner(0.0)).unwrap();
    let r = p.plan(&input_at(0.0, &ranges, &beams));
    assert!((r - 0.1 * cfg.omega).abs() < 1e-12);
    assert!(r < 1.0);
    // Zero amplitude: the wrapper commands zero.
    let mut p = SShape::new(SShapeConfig { amplitude: 0.0, ..cfg }, ConstantPlanner(0.0)).unwrap();
    assert_eq!(p.plan(&input_at(0.7, &ranges, &beams)), 0.0);
}

#[test]
fn invalid_config_names_the_field() {
    let e = SShape::new(SShapeConfig { omega: 0.0, ..SShapeConfig::default() }, ConstantPlanner(0.0))
        .unwrap_err();
    assert_eq!(e.field, "s_shape.omega");
    let e = SShape::new(SShapeConfig { epsilon: -0.1, ..SShapeConfig::default() }, ConstantPlanner(0.0))
        .unwrap_err();
    assert_eq!(e.field, "s_shape.epsilon");
}

#[test]
fn config_round_trips_through_toml_and_rejects_unknown_fields() {
    let cfg: SShapeConfig = toml::from_str("amplitude = 1.0").unwrap();
    assert_eq!(cfg.amplitude, 1.0);
    assert_eq!(cfg.epsilon, 0.1);
    assert!(toml::from_str::<SShapeConfig>("amplitud = 1.0").is_err());
}
