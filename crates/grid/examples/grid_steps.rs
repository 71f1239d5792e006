//! Runs the benchmark workload for a fixed number of steps (for `perf stat`, which reports
//! CPU time independent of machine load):
//! `cargo run --release -p trinav-grid --example grid_steps -- 128 16 faithful 20000`.

use trinav_grid::{workload::BenchWorkload, GridConfig, GridMap, GridMode};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(128);
    let sigma: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(16.0);
    let mode = if a.get(3).map(String::as_str) == Some("fast") { GridMode::Fast } else { GridMode::Faithful };
    let steps: usize = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let cfg = GridConfig { mode, ..GridConfig::with_resolution(n, sigma) };
    let mut map = GridMap::new(cfg.clone()).expect("valid config");
    let mut acc = 0.0f32;
    let t0 = std::time::Instant::now();
    let mut flight = BenchWorkload::new(cfg.coverage_m);
    map.reset(0.0, 0.0, 0.0);
    for _ in 0..steps {
        let ((x, y, yaw), beams, target) = flight.next_inputs();
        map.step(x, y, yaw, &beams, Some(target));
        acc += map.features()[0];
    }
    if let Some(dir) = a.get(5) {
        // Optional: write the last G and g as NPY (to check them with NumPy).
        let mut g = vec![0.0f32; n * n];
        map.full_grid(&mut g);
        let dir = std::path::Path::new(dir);
        trinav_grid::npy::write_f32(&dir.join("G_last.npy"), &g, &[n, n]).expect("write G");
        let m = cfg.reduce_to;
        trinav_grid::npy::write_f32(&dir.join("g_last.npy"), map.features(), &[m, m]).expect("write g");
        println!("features[0..4] = {:?}", &map.features()[..4]);
    }
    let us = t0.elapsed().as_secs_f64() * 1e6 / steps as f64;
    println!("n {n} sigma {sigma} {mode:?}: {us:.2} us/step wall ({steps} steps, checksum {acc})");
}
