//! Figures of the reproduction report (trinav-viz): suite layouts, trajectories of every
//! method on one instance, path-step panels (environment | G | g), training curves and
//! bars of energy and success per method.

use crate::method::MethodId;
use crate::runner::{Files, Instance, PlannerFactory, World};
use crate::summary::CellSummary;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use trinav_core::Planner;
use trinav_nav::LearnedPlanner;
use trinav_planners::{SShape, SShapeConfig};
use trinav_sim::{run_episode, Level, Sim, SimOptions, Suite, SuiteSize};
use trinav_viz::bars::{write_bars, BarChart, BarConfig, BarSeries, Whisker};
use trinav_viz::convert::world_of;
use trinav_viz::grid_panel::{write_grid_panel, GridPanel, PanelEnv};
use trinav_viz::trajectories::{write_trajectories, write_world, Trajectory, TrajectoryConfig};

/// A figure written to disk: PNG, and SVG when the drawing module supports it.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Caption for the report.
    pub caption: String,
    /// PNG file.
    pub png: PathBuf,
    /// SVG file, if written.
    pub svg: Option<PathBuf>,
}

/// The eight cells of `suite` (layout `seed`) as PNGs: the paper's test-environment figure.
pub fn suite_layouts(dir: &Path, suite: Suite, seed: u64) -> Result<Vec<Figure>> {
    let mut v = Vec::new();
    for size in SuiteSize::ALL {
        for level in Level::ALL {
            let sc = suite.cell(size, level, seed);
            let title = format!("{size} x {size} m, {level}");
            let files = write_world(
                &world_of(&sc, 0.0),
                &[],
                &title,
                420,
                &dir.join(format!("suite_{size}_{level}")),
            )?;
            v.push(Figure { caption: title, png: files.png, svg: Some(files.svg) });
        }
    }
    Ok(v)
}

/// Every method flown on one instance, overlaid, heading arrows coloured by yaw. Returns
/// the figure and each method's outcome.
pub fn trajectories(
    dir: &Path,
    factory: &dyn PlannerFactory,
    methods: &[String],
    inst: &Instance,
) -> Result<(Figure, Vec<(String, String)>)> {
    let sc = inst.scenario(&Files::new())?;
    let mut trajs = Vec::new();
    let mut outcomes = Vec::new();
    for m in methods {
        let mut planner = factory.make(m, &sc)?;
        let mut sim =
            Sim::new(&sc, inst.target, &SimOptions { seed: inst.sim_seed(), ..SimOptions::default() })?;
        let ep = run_episode(&mut sim, planner.as_mut())?;
        let mut poses: Vec<(f64, f64, f64)> = ep.records.iter().map(|r| (r.x, r.y, r.yaw)).collect();
        poses.push((ep.final_state.x, ep.final_state.y, ep.final_state.yaw));
        outcomes.push((m.clone(), ep.termination.as_str().to_string()));
        trajs.push(Trajectory {
            name: format!("{} ({})", MethodId::table_name_of(m), ep.termination.as_str()),
            poses,
        });
    }
    let cfg = TrajectoryConfig {
        title: match &inst.world {
            World::Suite { suite, size, level, layout_seed } => {
                format!(
                    "{suite} suite, {size} x {size} m {level}, layout {layout_seed}, target {}",
                    inst.target
                )
            }
            World::File { scenario, repeat } => {
                format!("{scenario}, repeat {repeat}, target {}", inst.target)
            }
        },
        arrow_every: if sc.workspace.x_max - sc.workspace.x_min < 10.0 { 6 } else { 12 },
        ..TrajectoryConfig::default()
    };
    let mut world = world_of(&sc, 0.0);
    world.targets = vec![world.targets[inst.target.min(world.targets.len() - 1)]];
    let files = write_trajectories(&world, &trajs, &cfg, &dir.join("trajectories"))?;
    Ok((Figure { caption: cfg.title, png: files.png, svg: Some(files.svg) }, outcomes))
}

/// The planner's grid map at one step of the episode, with the path flown so far.
struct Snapshot {
    step: usize,
    t: f64,
    pose: (f64, f64, f64),
    grid: trinav_grid::GridMap,
    path: Vec<(f64, f64)>,
}

/// Flies the learned planner (wrapped in S-shape when `sshape` is given) on `inst` and
/// draws `count` steps spread over the episode (preferring steps where G shows an obstacle
/// or the target) as environment | G | g panels; G is the planner's own grid map at that step.
pub fn path_steps(
    dir: &Path,
    planner: LearnedPlanner,
    sshape: Option<SShapeConfig>,
    inst: &Instance,
    count: usize,
) -> Result<Vec<Figure>> {
    let sc = inst.scenario(&Files::new())?;
    let mut sim = Sim::new(&sc, inst.target, &SimOptions { seed: inst.sim_seed(), ..SimOptions::default() })?;
    let mut snaps = fly_with_snapshots(&mut sim, planner, sshape)?;
    anyhow::ensure!(!snaps.is_empty(), "the policy has no grid map (a no-map policy?)");
    let outcome = sim.termination().map(|t| t.as_str()).unwrap_or("?");
    let mut figs = Vec::new();
    for k in informative_steps(&snaps, count) {
        let snap = &mut snaps[k];
        let t = sim.target();
        let mut world = world_of(&sc, snap.t);
        world.targets = vec![trinav_viz::Disc { x: t.x, y: t.y, radius: sim.target_radius() }];
        let env = PanelEnv { world, path: snap.path.clone(), pose: snap.pose };
        figs.push(draw_snapshot(dir, snap, env, outcome)?);
    }
    Ok(figs)
}

/// Flies the episode to its end, keeping the planner's grid map every fifth step.
fn fly_with_snapshots(
    sim: &mut Sim,
    planner: LearnedPlanner,
    sshape: Option<SShapeConfig>,
) -> Result<Vec<Snapshot>> {
    let mut wrapped =
        SShape::new(sshape.unwrap_or(SShapeConfig { amplitude: 0.0, ..SShapeConfig::default() }), planner)?;
    let use_sshape = sshape.is_some();
    wrapped.reset();
    let mut snaps = Vec::new();
    let mut path = Vec::new();
    while sim.termination().is_none() {
        let input = sim.planner_input();
        let r = if use_sshape { wrapped.plan(&input) } else { wrapped.inner_mut().plan(&input) };
        let s = sim.state();
        path.push((s.x, s.y));
        if let Some(g) = wrapped.inner().observer().grid() {
            if sim.step_index().is_multiple_of(5) {
                snaps.push(Snapshot {
                    step: sim.step_index(),
                    t: sim.time(),
                    pose: (s.x, s.y, s.yaw),
                    grid: g.clone(),
                    path: path.clone(),
                });
            }
        }
        sim.step(r)?;
    }
    Ok(snaps)
}

/// `count` snapshots spread evenly over the episode, from those where the map shows
/// something (an obstacle hill or the target valley) when there are enough of them.
fn informative_steps(snaps: &[Snapshot], count: usize) -> Vec<usize> {
    let informative: Vec<usize> = (0..snaps.len())
        .filter(|&k| {
            let st = snaps[k].grid.stats();
            st.max > 0.3 || st.min < -0.3
        })
        .collect();
    let pool: Vec<usize> = if informative.len() >= count { informative } else { (0..snaps.len()).collect() };
    if pool.len() <= count {
        pool
    } else {
        (0..count).map(|k| pool[(k * (pool.len() - 1)) / (count - 1).max(1)]).collect()
    }
}

/// One environment | G | g panel of a snapshot.
fn draw_snapshot(dir: &Path, snap: &mut Snapshot, env: PanelEnv, outcome: &str) -> Result<Figure> {
    let cfg = snap.grid.config().clone();
    let mut g = vec![0.0f32; cfg.n * cfg.n];
    snap.grid.full_grid(&mut g);
    let st = snap.grid.stats();
    let title = format!(
        "step {}  t = {:.1} s  min(G) = {:.2}  max(G) = {:.2}  (episode: {outcome})",
        snap.step, snap.t, st.min, st.max
    );
    let panel = GridPanel {
        title: title.clone(),
        n: cfg.n,
        grid: &g,
        m: cfg.reduce_to,
        features: snap.grid.features(),
        coverage_m: cfg.coverage_m,
        env: Some(env),
    };
    let files = write_grid_panel(&panel, &dir.join(format!("path_step_{:04}", snap.step)))?;
    Ok(Figure { caption: title, png: files.png, svg: Some(files.svg) })
}

/// Training curves from a `progress.csv` (value loss, policy-gradient loss, entropy, total
/// loss, return, success rate), as PNG and SVG.
pub fn training_curves(csv: &Path, stem: &Path, title: &str) -> Result<Figure> {
    use trinav_viz::curves::{write_curves, CurvesFigure, Panel, Series};
    let (header, cols) = trinav_ppo::log::read_csv(csv).map_err(|e| anyhow::anyhow!("{e}"))?;
    let col = |name: &str| header.iter().position(|h| h == name).map(|i| &cols[i]);
    let x = col("time/total_timesteps").context("progress.csv has no time/total_timesteps")?;
    let series = |name: &str| Series {
        label: name.to_string(),
        points: col(name).map(|y| x.iter().copied().zip(y.iter().copied()).collect()).unwrap_or_default(),
    };
    let panel = |t: &str, names: &[&str]| Panel {
        title: t.to_string(),
        y_label: String::new(),
        series: names.iter().map(|n| series(n)).collect(),
    };
    let fig = CurvesFigure {
        title: format!("PPO training: {title}"),
        x_label: "environment steps".into(),
        panels: vec![
            panel("train/value_loss", &["train/value_loss"]),
            panel("train/policy_gradient_loss", &["train/policy_gradient_loss"]),
            panel("train/entropy_loss", &["train/entropy_loss"]),
            panel("train/loss", &["train/loss"]),
            panel("return", &["rollout/ep_rew_mean", "eval/mean_reward"]),
            panel("eval/success_rate", &["eval/success_rate"]),
        ],
    };
    let files = write_curves(&fig, stem)?;
    Ok(Figure { caption: format!("Training curves, {title}"), png: files.png, svg: Some(files.svg) })
}

/// Grouped bars per level of one world size: one series per method; `value` picks the
/// bar and its whisker from a cell.
#[allow(clippy::too_many_arguments)]
pub fn method_bars(
    stem: &Path,
    title: &str,
    y_label: &str,
    size: SuiteSize,
    cells: &[CellSummary],
    methods: &[String],
    value: &dyn Fn(&CellSummary) -> Option<(f64, Whisker)>,
    y_max: Option<f64>,
) -> Result<Option<Figure>> {
    let levels: Vec<Level> =
        Level::ALL.into_iter().filter(|l| cells.iter().any(|c| c.cell.is_suite(size, *l))).collect();
    if levels.is_empty() {
        return Ok(None);
    }
    let mut series = Vec::new();
    for m in methods {
        let mut values = Vec::new();
        let mut whiskers = Vec::new();
        for l in &levels {
            let v = cells.iter().find(|c| c.cell.is_suite(size, *l) && &c.method == m).and_then(value);
            values.push(v.map(|x| x.0));
            whiskers.push(v.map(|x| x.1));
        }
        if values.iter().any(|v| v.is_some()) {
            series.push(BarSeries { name: MethodId::table_name_of(m).to_string(), values, whiskers });
        }
    }
    if series.is_empty() {
        return Ok(None);
    }
    let chart = BarChart {
        title: title.to_string(),
        y_label: y_label.to_string(),
        groups: levels.iter().map(|l| l.to_string()).collect(),
        series,
    };
    let files = write_bars(&chart, &BarConfig { width: 1000, y_max, ..BarConfig::default() }, stem)?;
    Ok(Some(Figure { caption: title.to_string(), png: files.png, svg: Some(files.svg) }))
}
