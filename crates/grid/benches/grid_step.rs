//! One full grid step (update, decay, three beam marks, target mark, extraction) for the
//! paper's three resolutions in both modes.
//! Run: `cargo bench -p trinav-grid --bench grid_step`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use trinav_grid::{workload::BenchWorkload, GridConfig, GridMap, GridMode};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("grid_step");
    for (n, sigma) in [(32usize, 4.0f64), (128, 16.0), (256, 32.0)] {
        for mode in [GridMode::Faithful, GridMode::Fast] {
            let cfg = GridConfig { mode, ..GridConfig::with_resolution(n, sigma) };
            let mut map = GridMap::new(cfg.clone()).unwrap();
            let mut flight = BenchWorkload::new(cfg.coverage_m);
            map.reset(0.0, 0.0, 0.0);
            group.bench_function(format!("n{n}_sigma{sigma}_{mode:?}"), |b| {
                b.iter(|| {
                    let ((x, y, yaw), beams, target) = flight.next_inputs();
                    map.step(x, y, yaw, &beams, Some(target));
                    black_box(map.features()[0]);
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
