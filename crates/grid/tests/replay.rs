//! Trace replay and the NPY writer.

use trinav_grid::{npy, replay, BeamSample, GridConfig, GridMap};

const FIXTURE: &str = include_str!("data/fixture_trace.jsonl");

#[test]
fn parses_the_fixture_trace() {
    let tr = replay::parse_trace(FIXTURE).unwrap();
    let h = &tr.header;
    assert_eq!(h.beams.len(), 3);
    assert!((h.beams[1].angle - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert_eq!((h.beams[0].mount_x, h.beams[1].mount_y), (0.03, 0.03));
    assert_eq!(h.max_range, 4.0);
    assert_eq!(h.circles.len(), 2);
    assert_eq!(h.walls.len(), 1);
    assert_eq!(h.walls[0].thickness, 0.1);
    assert_eq!(h.target.unwrap().x, 2.0);
    assert_eq!(h.workspace, Some((-2.5, 2.5, -2.5, 2.5)));
    assert_eq!(tr.steps.len(), 40, "the outcome line is skipped");
    assert_eq!(tr.steps[0].ranges, vec![None, Some(1.12), None]);
    assert_eq!(tr.steps[3].dynamic.len(), 1);
}

#[test]
fn replay_rebuilds_the_map() {
    let tr = replay::parse_trace(FIXTURE).unwrap();
    let mut map = GridMap::new(GridConfig::default()).unwrap();
    let mut beams = vec![BeamSample { angle: 0.0, mount_x: 0.0, mount_y: 0.0, range: None }; 3];
    let mut max_seen = 0.0f32;
    for (k, s) in tr.steps.iter().enumerate() {
        if k == 0 {
            map.reset(s.x, s.y, s.yaw);
        }
        tr.beams_at(k, &mut beams);
        map.step(s.x, s.y, s.yaw, &beams, tr.target_xy());
        max_seen = max_seen.max(map.stats().max);
    }
    assert!(max_seen > 0.9, "obstacles within 1 m are marked");
}

#[test]
fn bad_traces_name_the_problem() {
    let e = replay::parse_trace("").unwrap_err();
    assert!(e.message.contains("empty"));
    let e = replay::parse_trace("{\"sensors\": {}}\n").unwrap_err();
    assert!(e.message.contains("sensors.beams"), "{e}");
    let head = "{\"sensors\": {\"beams\": [{\"angle\": 0.0}], \"max_range\": 4.0}}\n";
    let e = replay::parse_trace(&format!("{head}{{\"x\": 0, \"y\": 0, \"ranges\": [1.0]}}\n")).unwrap_err();
    assert_eq!(e.line, 2);
    assert!(e.message.contains("`yaw`"), "{e}");
    let e =
        replay::parse_trace(&format!("{head}{{\"x\": 0, \"y\": 0, \"yaw\": 0, \"ranges\": [1.0, 2.0]}}\n"))
            .unwrap_err();
    assert!(e.message.contains("ranges"));
    // Beyond max range counts as no return; unknown keys are ignored.
    let tr = replay::parse_trace(&format!(
        "{head}{{\"x\": 0, \"y\": 0, \"yaw\": 0, \"ranges\": [9.0], \"foo\": 1}}\n"
    ))
    .unwrap();
    let mut b = [BeamSample { angle: 0.0, mount_x: 0.0, mount_y: 0.0, range: Some(1.0) }];
    tr.beams_at(0, &mut b);
    assert_eq!(b[0].range, None);
}

#[test]
fn npy_header_round_trips_and_is_aligned() {
    for shape in [vec![128usize, 128], vec![8, 8], vec![5]] {
        let count: usize = shape.iter().product();
        let data: Vec<f32> = (0..count).map(|k| k as f32 * 0.5 - 3.0).collect();
        let bytes = npy::encode_f32(&data, &shape).unwrap();
        let h = npy::parse_header(&bytes).unwrap();
        assert_eq!(h.descr, "<f4");
        assert!(!h.fortran_order);
        assert_eq!(h.shape, shape);
        assert_eq!(h.data_offset % 64, 0, "NPY v1.0 pads the header to 64 bytes");
        assert_eq!(bytes[h.data_offset - 1], b'\n');
        assert_eq!(bytes.len(), h.data_offset + 4 * count);
        let back: Vec<f32> = bytes[h.data_offset..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(back, data);
    }
    assert!(npy::encode_f32(&[1.0, 2.0], &[3]).is_err());
}

#[test]
fn npy_write_is_atomic_and_readable() {
    let dir = std::env::temp_dir().join(format!("trinav_grid_npy_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("G_000120.npy");
    npy::write_f32(&p, &[1.0, -1.0, 0.25, 0.0], &[2, 2]).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(npy::parse_header(&bytes).unwrap().shape, vec![2, 2]);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `replay` writes exactly the chosen steps, and what it writes is the map stepped by hand.
#[test]
fn replay_writes_the_selected_steps_as_stepped_by_hand() {
    let tr = replay::parse_trace(FIXTURE).unwrap();
    let dir = std::env::temp_dir().join(format!("trinav-grid-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let select = replay::StepSelection { every: 20, steps: vec![25] };
    let mut seen = Vec::new();
    let written = replay::replay::<replay::ReplayRunError>(&tr, GridConfig::default(), &select, &dir, |f| {
        assert_eq!(f.path.len(), f.index + 1);
        seen.push((f.index, f.map.features().to_vec()));
        Ok(())
    })
    .unwrap();
    assert_eq!(written, 3);
    assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), vec![0, 20, 25]);
    let mut map = GridMap::new(GridConfig::default()).unwrap();
    let mut beams = vec![BeamSample { angle: 0.0, mount_x: 0.0, mount_y: 0.0, range: None }; 3];
    for (k, s) in tr.steps.iter().enumerate().take(26) {
        if k == 0 {
            map.reset(s.x, s.y, s.yaw);
        }
        tr.beams_at(k, &mut beams);
        map.step(s.x, s.y, s.yaw, &beams, tr.target_xy());
    }
    assert_eq!(seen[2].1, map.features());
    let g = std::fs::read(dir.join("g_000025.npy")).unwrap();
    assert_eq!(g, npy::encode_f32(map.features(), &[8, 8]).unwrap());
    assert!(dir.join("G_000020.npy").exists() && !dir.join("G_000010.npy").exists());
    let empty = replay::Trace { steps: Vec::new(), ..tr };
    let r =
        replay::replay::<replay::ReplayRunError>(&empty, GridConfig::default(), &select, &dir, |_| Ok(()));
    assert!(matches!(r, Err(replay::ReplayRunError::NoSteps)));
    let _ = std::fs::remove_dir_all(&dir);
}
