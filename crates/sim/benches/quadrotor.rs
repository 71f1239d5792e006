//! Quadrotor model speed: control steps (0.1 s of flight = 100 physics substeps at 1 kHz,
//! 50 attitude/rate and 10 position/velocity controller updates) per second on one core.
//!
//! Run: `cargo bench -p trinav-sim --bench quadrotor`

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use trinav_core::{Pose2, Vec2};
use trinav_sim::quadrotor::{Quadrotor, QuadrotorConfig};
use trinav_sim::{Dynamics, Setpoint};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("quadrotor");
    g.throughput(Throughput::Elements(1));
    let mut q = Quadrotor::new(QuadrotorConfig::default()).unwrap();
    q.reset(Pose2::new(0.0, 0.0, 0.0), 0.3, 0.5);
    let mut k = 0u64;
    g.bench_function("control_step_0.1s", |b| {
        b.iter(|| {
            // A varying yaw-rate command and a light wind, as in an episode.
            k += 1;
            let r = if (k / 20).is_multiple_of(2) { 0.8 } else { -0.8 };
            let sp = Setpoint { u: 0.5, v: 0.0, z: 0.3, r };
            black_box(q.step(black_box(&sp), 0.1, Vec2::new(0.1, -0.2)))
        })
    });
    let cfg = QuadrotorConfig { physics_rate_hz: 500, ..QuadrotorConfig::default() };
    let mut q500 = Quadrotor::new(cfg).unwrap();
    q500.reset(Pose2::new(0.0, 0.0, 0.0), 0.3, 0.5);
    g.bench_function("control_step_0.1s_physics_500hz", |b| {
        b.iter(|| {
            k += 1;
            let r = if (k / 20).is_multiple_of(2) { 0.8 } else { -0.8 };
            let sp = Setpoint { u: 0.5, v: 0.0, z: 0.3, r };
            black_box(q500.step(black_box(&sp), 0.1, Vec2::new(0.1, -0.2)))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
