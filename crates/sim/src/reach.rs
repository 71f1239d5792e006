//! Reachability of a scenario's targets: a breadth-first search over an occupancy grid of
//! the workspace in which every static obstacle is inflated by the vehicle's body radius
//! plus a margin.
//!
//! Moving obstacles are left out (they move on, so they never block a route for good);
//! the workspace boundary bounds the grid (a route may not leave it). The grid is an
//! approximation: a cell is blocked when its centre lies within the inflated obstacle, and
//! moves are 4-connected, so a gap narrower than about one cell beyond the inflation may
//! be judged closed; the world generators use it as a feasibility filter, where erring on
//! the closed side is the safe direction. The vehicle's turn radius is not modelled here:
//! the generators' spacing rules keep room to turn (docs/families.md).

use crate::scenario::Scenario;
use std::collections::VecDeque;
use trinav_core::Vec2;

/// Cells along the workspace's longer side (about 2 cm in a 5 m world, 8 cm in a 20 m one).
pub const REACH_CELLS: usize = 256;

/// Clearance beyond the body radius that a reachable route keeps from every static
/// obstacle (m): the oracle planner's default safety margin.
pub const REACH_MARGIN_M: f64 = 0.05;

/// The occupancy grid of a scenario's static obstacles.
#[derive(Debug, Clone)]
pub struct ReachGrid {
    origin: Vec2,
    cell_m: f64,
    nx: usize,
    ny: usize,
    blocked: Vec<bool>,
}

impl ReachGrid {
    /// The grid of `sc` with obstacles inflated by `vehicle.body_radius + margin_m`.
    pub fn new(sc: &Scenario, margin_m: f64) -> Self {
        let ws = sc.workspace;
        let cell_m = ws.width().max(ws.height()) / REACH_CELLS as f64;
        let nx = ((ws.width() / cell_m).ceil() as usize).max(1);
        let ny = ((ws.height() / cell_m).ceil() as usize).max(1);
        let origin = Vec2::new(ws.x_min, ws.y_min);
        let mut blocked = vec![false; nx * ny];
        let inflate = sc.vehicle.body_radius + margin_m;
        for o in sc.obstacles.iter().filter(|o| !o.is_dynamic()) {
            let shape = o.shape_at(0.0);
            let (lo, hi) = shape.aabb();
            let to_cell =
                |v: f64, o: f64, n: usize| (((v - o) / cell_m).floor().max(0.0) as usize).min(n - 1);
            let (i0, i1) = (to_cell(lo.x - inflate, origin.x, nx), to_cell(hi.x + inflate, origin.x, nx));
            let (j0, j1) = (to_cell(lo.y - inflate, origin.y, ny), to_cell(hi.y + inflate, origin.y, ny));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let c =
                        Vec2::new(origin.x + (i as f64 + 0.5) * cell_m, origin.y + (j as f64 + 0.5) * cell_m);
                    if shape.surface_distance(c) < inflate {
                        blocked[j * nx + i] = true;
                    }
                }
            }
        }
        Self { origin, cell_m, nx, ny, blocked }
    }

    /// The cell index of a point inside the grid.
    fn cell(&self, p: Vec2) -> Option<usize> {
        let i = ((p.x - self.origin.x) / self.cell_m).floor();
        let j = ((p.y - self.origin.y) / self.cell_m).floor();
        if i < 0.0 || j < 0.0 {
            return None;
        }
        let (i, j) = ((i as usize).min(self.nx - 1), (j as usize).min(self.ny - 1));
        Some(j * self.nx + i)
    }

    /// Every cell reachable from `from` (an empty set when `from` is blocked).
    fn flood(&self, from: Vec2) -> Vec<bool> {
        let mut seen = vec![false; self.blocked.len()];
        let Some(s) = self.cell(from).filter(|&s| !self.blocked[s]) else { return seen };
        let mut queue = VecDeque::from([s]);
        seen[s] = true;
        while let Some(c) = queue.pop_front() {
            let (i, j) = (c % self.nx, c / self.nx);
            let mut visit = |n: usize| {
                if !seen[n] && !self.blocked[n] {
                    seen[n] = true;
                    queue.push_back(n);
                }
            };
            if i > 0 {
                visit(c - 1);
            }
            if i + 1 < self.nx {
                visit(c + 1);
            }
            if j > 0 {
                visit(c - self.nx);
            }
            if j + 1 < self.ny {
                visit(c + self.nx);
            }
        }
        seen
    }
}

/// Indices of the targets of `sc` that no route from the start reaches, with every static
/// obstacle inflated by the body radius plus `margin_m` (all of them when the start itself
/// is blocked).
pub fn unreachable_targets(sc: &Scenario, margin_m: f64) -> Vec<usize> {
    let grid = ReachGrid::new(sc, margin_m);
    let seen = grid.flood(sc.start.pose().position());
    sc.targets
        .iter()
        .enumerate()
        .filter(|(_, t)| !grid.cell(t.position()).is_some_and(|c| seen[c]))
        .map(|(i, _)| i)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::ObstacleSpec;
    use crate::scenario::{StartPose, Target};
    use crate::workspace::Workspace;

    fn world(obstacles: Vec<ObstacleSpec>) -> Scenario {
        let mut sc = Scenario::empty(
            "t",
            Workspace::centred_square(4.0),
            StartPose { x: -1.5, y: 0.0, yaw: 0.0 },
            Target { x: 1.5, y: 0.0, radius: 0.1 },
        );
        sc.obstacles = obstacles;
        sc
    }

    #[test]
    fn a_wall_across_the_workspace_cuts_the_target_off_and_a_gap_reopens_it() {
        let wall =
            |a: (f64, f64), b: (f64, f64)| ObstacleSpec::wall(Vec2::new(a.0, a.1), Vec2::new(b.0, b.1), 0.1);
        assert!(unreachable_targets(&world(vec![]), REACH_MARGIN_M).is_empty());
        assert_eq!(unreachable_targets(&world(vec![wall((0.0, -2.0), (0.0, 2.0))]), REACH_MARGIN_M), vec![0]);
        // A 0.5 m gap leaves 0.5 - 0.1 - 2 * 0.12 = 0.16 m for the inflated centre: open.
        let gapped = vec![wall((0.0, -2.0), (0.0, -0.25)), wall((0.0, 0.25), (0.0, 2.0))];
        assert!(unreachable_targets(&world(gapped), REACH_MARGIN_M).is_empty());
        // A 0.3 m gap is narrower than the inflated body (0.1 thickness + 2 * 0.12): closed.
        let narrow = vec![wall((0.0, -2.0), (0.0, -0.15)), wall((0.0, 0.15), (0.0, 2.0))];
        assert_eq!(unreachable_targets(&world(narrow), REACH_MARGIN_M), vec![0]);
    }

    #[test]
    fn movers_do_not_block_and_a_blocked_start_reaches_nothing() {
        let mover = ObstacleSpec::linear(0.0, -2.0, 0.3, Vec2::new(0.0, 2.0), 0.25, 0.0);
        assert!(unreachable_targets(&world(vec![mover]), REACH_MARGIN_M).is_empty());
        let on_start = ObstacleSpec::cylinder(-1.5, 0.2, 0.15);
        assert_eq!(unreachable_targets(&world(vec![on_start]), REACH_MARGIN_M), vec![0]);
    }
}
