//! Plan time per step of every planner on a typical input.
//!
//! The input is taken from a paper cell (5 x 5 m, high congestion, layout 0) after the
//! planner has driven the vehicle for 20 steps, so warm starts and point memories are in
//! their steady state. Run: `cargo bench -p trinav-planners --bench plan`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use trinav_core::Planner;
use trinav_planners::{
    Apf, ApfConfig, Dwa, DwaConfig, Mpc, MpcConfig, Oracle, OracleConfig, SShape, SShapeConfig,
};
use trinav_sim::{DynamicsKind, Level, Sim, SimOptions, Suite, SuiteSize};

fn warm_sim(p: &mut dyn Planner, size: SuiteSize) -> Sim {
    let sc = Suite::Dense.cell(size, Level::High, 0);
    let opts = SimOptions { dynamics: DynamicsKind::Kinematic, sensor_noise: false, seed: 0 };
    let mut sim = Sim::new(&sc, 0, &opts).expect("paper cell builds");
    p.reset();
    for _ in 0..20 {
        if sim.termination().is_some() {
            break;
        }
        let r = p.plan(&sim.planner_input());
        sim.step(r).expect("finite command");
    }
    sim
}

fn bench_planners(c: &mut Criterion) {
    let planners: Vec<Box<dyn Planner>> = vec![
        Box::new(Mpc::new(MpcConfig::default()).unwrap()),
        Box::new(Dwa::new(DwaConfig::default()).unwrap()),
        Box::new(Apf::new(ApfConfig::default()).unwrap()),
        Box::new(Oracle::new(OracleConfig::default()).unwrap()),
        Box::new(SShape::new(SShapeConfig::default(), Mpc::new(MpcConfig::default()).unwrap()).unwrap()),
    ];
    let mut group = c.benchmark_group("plan");
    for mut p in planners {
        for size in [SuiteSize::S5, SuiteSize::S20] {
            let sim = warm_sim(p.as_mut(), size);
            let input = sim.planner_input();
            let label =
                format!("{}/{}", p.name(), if size == SuiteSize::S5 { "5x5-high" } else { "20x20-high" });
            group.bench_function(label, |b| b.iter(|| black_box(p.plan(black_box(&input)))));
        }
    }
    group.finish();
}

criterion_group!(benches, bench_planners);
criterion_main!(benches);
