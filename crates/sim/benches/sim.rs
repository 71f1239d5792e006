//! Simulator throughput: `cargo bench -p trinav-sim --bench sim`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use trinav_core::{GoalPlanner, GoalPlannerConfig, Planner};
use trinav_sim::{bench::scaling_world, DynamicsKind, Level, Sim, SimOptions, Suite, SuiteSize};

fn run(sim: &mut Sim, p: &mut GoalPlanner, n: usize) {
    for _ in 0..n {
        let r = p.plan(&sim.planner_input());
        if sim.step(r).map_or(true, |s| s.termination.is_some()) {
            let s = sim.options().seed + 1;
            sim.reset(s);
        }
    }
}

fn kinematic(c: &mut Criterion) {
    let sc = Suite::Dense.cell(SuiteSize::S20, Level::High, 1);
    let mut g = c.benchmark_group("kinematic_20x20_high");
    g.throughput(Throughput::Elements(1000));
    let mut sim = Sim::new(&sc, 0, &SimOptions::default()).unwrap();
    let mut p = GoalPlanner::new(GoalPlannerConfig::default()).unwrap();
    g.bench_function("1000_steps", |b| b.iter(|| run(&mut sim, &mut p, 1000)));
    g.finish();
}

fn quadrotor(c: &mut Criterion) {
    let sc = Suite::Dense.cell(SuiteSize::S20, Level::High, 1);
    let opts = SimOptions { dynamics: DynamicsKind::Quadrotor, ..Default::default() };
    let Ok(mut sim) = Sim::new(&sc, 0, &opts) else { return };
    let mut g = c.benchmark_group("quadrotor_20x20_high");
    g.throughput(Throughput::Elements(10));
    let mut p = GoalPlanner::new(GoalPlannerConfig::default()).unwrap();
    g.bench_function("10_steps", |b| b.iter(|| run(&mut sim, &mut p, 10)));
    g.finish();
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("obstacle_scaling");
    g.throughput(Throughput::Elements(1000));
    for n in [10usize, 100, 1000] {
        let sc = scaling_world(n, 1);
        for grid in [true, false] {
            let mut sim = Sim::new(&sc, 0, &SimOptions::default()).unwrap();
            sim.set_broadphase(grid);
            let mut p = GoalPlanner::new(GoalPlannerConfig::default()).unwrap();
            let id = BenchmarkId::new(if grid { "grid" } else { "brute" }, n);
            g.bench_with_input(id, &n, |b, _| b.iter(|| run(&mut sim, &mut p, 1000)));
        }
    }
    g.finish();
}

criterion_group!(benches, kinematic, quadrotor, scaling);
criterion_main!(benches);
