//! The conversions into [`World`]: from a simulator scenario at a time, and from a grid
//! replay step (the trace's header and step line), both in the simulator's conventions.

use crate::grid_panel::{GridPanel, PanelEnv};
use crate::world::{Disc, MovingDisc, Wall, World};
use trinav_grid::replay::{ReplayFrame, Trace};
use trinav_sim::{ObstacleSpec, Scenario};

/// What `sc` shows at time `t` (s): every target, static obstacles, moving obstacles
/// where they are at `t` with their movement range.
pub fn world_of(sc: &Scenario, t: f64) -> World {
    let w = sc.workspace;
    let mut world = World {
        workspace: Some((w.x_min, w.x_max, w.y_min, w.y_max)),
        start: Some((sc.start.x, sc.start.y, sc.start.yaw)),
        targets: sc.targets.iter().map(|t| Disc { x: t.x, y: t.y, radius: t.radius }).collect(),
        ..World::default()
    };
    for o in &sc.obstacles {
        match *o {
            ObstacleSpec::Wall { x1, y1, x2, y2, thickness } => {
                world.walls.push(Wall { x1, y1, x2, y2, thickness })
            }
            ObstacleSpec::Cylinder { x, y, radius, motion: None } => {
                world.cylinders.push(Disc { x, y, radius })
            }
            ObstacleSpec::Cylinder { radius, .. } => {
                let (p, (a, b)) = (o.position_at(t), o.movement_range());
                world.moving.push(MovingDisc {
                    at: Disc { x: p.x, y: p.y, radius },
                    range: vec![(a.x, a.y), (b.x, b.y)],
                });
            }
        }
    }
    world
}

/// The world of a replayed trace at `frame`'s step: the header's obstacles and target,
/// the step's moving obstacles (positions only; a trace has no ranges), the start (the
/// header's, else the first step) with the first step's heading.
pub fn replay_world(trace: &Trace, frame: &ReplayFrame<'_>) -> World {
    let header = &trace.header;
    let yaw0 = trace.steps.first().map_or(0.0, |s| s.yaw);
    World {
        workspace: header.workspace,
        start: Some(header.start.unwrap_or(frame.path[0])).map(|(x, y)| (x, y, yaw0)),
        targets: header.target.into_iter().collect(),
        cylinders: header.circles.clone(),
        walls: header.walls.clone(),
        moving: frame.step.dynamic.iter().map(|&at| MovingDisc { at, range: Vec::new() }).collect(),
    }
}

/// The environment | G | g panel of a replay step, titled with the step, time, the
/// range of G and `mode`.
pub fn replay_panel<'a>(trace: &Trace, frame: &'a ReplayFrame<'a>, mode: &str) -> GridPanel<'a> {
    let s = frame.step;
    let cfg = frame.map.config();
    let st = frame.map.stats();
    GridPanel {
        title: format!(
            "step {}  t = {:.1} s   min(G) = {:.2}  max(G) = {:.2}  ({mode})",
            frame.index, s.t, st.min, st.max
        ),
        n: cfg.n,
        grid: frame.grid,
        m: cfg.reduce_to,
        features: frame.map.features(),
        coverage_m: cfg.coverage_m,
        env: Some(PanelEnv {
            world: replay_world(trace, frame),
            path: frame.path.to_vec(),
            pose: (s.x, s.y, s.yaw),
        }),
    }
}
