//! The one world type of every figure, in the simulator's conventions: world frame x
//! right, y up, metres; a wall is a segment (x1, y1)-(x2, y2) and a full thickness (all
//! points within thickness / 2, rounded ends), as `trinav_sim::ObstacleSpec::Wall`.
//!
//! Colours follow the paper's test-environment figure: static obstacles gray, moving
//! ones red with their movement range orange, start a blue cross with the heading a
//! purple triangle, targets green.

use crate::legend::{LegendItem, Mark};
use crate::{DrawError, VizError};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::f64::consts::PI;

pub use trinav_grid::shapes::{Disc, Wall};

/// A moving cylinder where it is drawn, and the polyline of its centre's movement range.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingDisc {
    /// Position drawn (e.g. at t = 0) and radius.
    pub at: Disc,
    /// Centre path of the movement range (m); fewer than two points draw no line.
    pub range: Vec<(f64, f64)>,
}

/// What a figure shows of a world.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct World {
    /// Workspace (x_min, x_max, y_min, y_max) in m; `None` fits the contents.
    pub workspace: Option<(f64, f64, f64, f64)>,
    /// Start pose (x m, y m, yaw rad).
    pub start: Option<(f64, f64, f64)>,
    /// Targets (drawn at least a few pixels wide).
    pub targets: Vec<Disc>,
    /// Static cylinders.
    pub cylinders: Vec<Disc>,
    /// Static walls.
    pub walls: Vec<Wall>,
    /// Moving cylinders.
    pub moving: Vec<MovingDisc>,
}

pub(crate) const GRAY: RGBColor = RGBColor(128, 128, 128);
pub(crate) const ORANGE: RGBColor = RGBColor(255, 140, 0);
pub(crate) const PURPLE: RGBColor = RGBColor(128, 0, 160);
pub(crate) const GREEN: RGBColor = RGBColor(30, 160, 60);
pub(crate) const MOVING: RGBColor = RGBColor(230, 40, 40);

/// The series palette of every figure (matplotlib's `tab10`).
pub(crate) const TAB10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The chart every world is drawn on (metres both ways).
pub type WorldChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn finite(field: &str, v: f64) -> Result<(), VizError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(VizError::input(field, format!("must be finite, got {v}")))
    }
}

fn disc_ok(field: &str, d: &Disc) -> Result<(), VizError> {
    finite(&format!("{field}.x"), d.x)?;
    finite(&format!("{field}.y"), d.y)?;
    finite(&format!("{field}.radius"), d.radius)?;
    if d.radius < 0.0 {
        return Err(VizError::input(format!("{field}.radius"), format!("must be >= 0, got {}", d.radius)));
    }
    Ok(())
}

/// Polygon of the capsule around segment a-b with radius r (a disc if a == b).
pub(crate) fn capsule(a: (f64, f64), b: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    let theta = (b.1 - a.1).atan2(b.0 - a.0);
    let n = 24;
    let half = |c: (f64, f64), from: f64| {
        (0..=n).map(move |k| {
            let phi = from + PI * k as f64 / n as f64;
            (c.0 + r * phi.cos(), c.1 + r * phi.sin())
        })
    };
    half(b, theta - PI / 2.0).chain(half(a, theta + PI / 2.0)).collect()
}

impl World {
    /// Checks every value; the error names the field, prefixed by `name` (e.g. `world`).
    pub fn validate(&self, name: &str) -> Result<(), VizError> {
        if let Some((x0, x1, y0, y1)) = self.workspace {
            let ok = [x0, x1, y0, y1].iter().all(|v| v.is_finite()) && x1 > x0 && y1 > y0;
            if !ok {
                return Err(VizError::input(
                    format!("{name}.workspace"),
                    format!(
                        "need finite bounds with x_max > x_min and y_max > y_min, got {:?}",
                        (x0, x1, y0, y1)
                    ),
                ));
            }
        }
        if let Some((x, y, yaw)) = self.start {
            for (k, v) in [("x", x), ("y", y), ("yaw", yaw)] {
                finite(&format!("{name}.start.{k}"), v)?;
            }
        }
        for (i, d) in self.targets.iter().enumerate() {
            disc_ok(&format!("{name}.targets[{i}]"), d)?;
        }
        for (i, d) in self.cylinders.iter().enumerate() {
            disc_ok(&format!("{name}.cylinders[{i}]"), d)?;
        }
        for (i, w) in self.walls.iter().enumerate() {
            for (k, v) in [("x1", w.x1), ("y1", w.y1), ("x2", w.x2), ("y2", w.y2), ("thickness", w.thickness)]
            {
                finite(&format!("{name}.walls[{i}].{k}"), v)?;
            }
        }
        for (i, m) in self.moving.iter().enumerate() {
            disc_ok(&format!("{name}.moving[{i}].at"), &m.at)?;
            for (k, p) in m.range.iter().enumerate() {
                finite(&format!("{name}.moving[{i}].range[{k}].x"), p.0)?;
                finite(&format!("{name}.moving[{i}].range[{k}].y"), p.1)?;
            }
        }
        Ok(())
    }

    /// The workspace, or the box around everything shown plus `extra` points, 0.5 m wider.
    pub fn bounds(&self, extra: &[(f64, f64)]) -> (f64, f64, f64, f64) {
        if let Some(b) = self.workspace {
            return b;
        }
        let discs = self.targets.iter().chain(&self.cylinders).chain(self.moving.iter().map(|m| &m.at));
        let mut pts: Vec<(f64, f64)> = discs.map(|d| (d.x, d.y)).collect();
        pts.extend(self.walls.iter().flat_map(|w| [(w.x1, w.y1), (w.x2, w.y2)]));
        pts.extend(self.start.map(|s| (s.0, s.1)));
        pts.extend_from_slice(extra);
        let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in pts.into_iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
        }
        if !b.0.is_finite() {
            return (-1.0, 1.0, -1.0, 1.0);
        }
        (b.0 - 0.5, b.1 + 0.5, b.2 - 0.5, b.3 + 0.5)
    }

    /// Legend entries for the kinds of things present.
    pub fn legend(&self) -> Vec<LegendItem> {
        let mut v = Vec::new();
        if !self.cylinders.is_empty() || !self.walls.is_empty() {
            v.push(LegendItem::new("static obstacle", Mark::Box(GRAY)));
        }
        if !self.moving.is_empty() {
            v.push(LegendItem::new("moving obstacle", Mark::Box(MOVING)));
            v.push(LegendItem::new("its range", Mark::Line(ORANGE)));
        }
        if self.start.is_some() {
            v.push(LegendItem::new("start", Mark::Cross(BLUE)));
        }
        if !self.targets.is_empty() {
            v.push(LegendItem::new("target", Mark::Dot(GREEN)));
        }
        v
    }

    /// Draws the obstacles, the targets and the workspace edge (not the start).
    pub fn draw_on<DB: DrawingBackend>(&self, chart: &mut WorldChart<'_, DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let (xr, yr) = (chart.x_range(), chart.y_range());
        let (x0, x1, y0, y1) = (xr.start, xr.end, yr.start, yr.end);
        let span = (x1 - x0).max(y1 - y0);
        let poly = |pts: Vec<(f64, f64)>, c: RGBAColor| Polygon::new(pts, c.filled());
        let discs =
            self.cylinders.iter().map(|d| poly(capsule((d.x, d.y), (d.x, d.y), d.radius), GRAY.to_rgba()));
        chart.draw_series(discs).map_err(DrawError::of)?;
        let walls = self.walls.iter().map(|w| {
            // A wall of zero thickness still shows as a thin capsule.
            let r = (0.5 * w.thickness).max(0.002 * span);
            poly(capsule((w.x1, w.y1), (w.x2, w.y2), r), GRAY.to_rgba())
        });
        chart.draw_series(walls).map_err(DrawError::of)?;
        let moving = self
            .moving
            .iter()
            .map(|m| poly(capsule((m.at.x, m.at.y), (m.at.x, m.at.y), m.at.radius), MOVING.mix(0.85)));
        chart.draw_series(moving).map_err(DrawError::of)?;
        let ranges = self.moving.iter().filter(|m| m.range.len() >= 2);
        chart
            .draw_series(ranges.map(|m| PathElement::new(m.range.clone(), ORANGE.stroke_width(3))))
            .map_err(DrawError::of)?;
        let targets = self.targets.iter().map(|t| {
            let r = t.radius.max(0.008 * span);
            poly(capsule((t.x, t.y), (t.x, t.y), r), GREEN.to_rgba())
        });
        chart.draw_series(targets).map_err(DrawError::of)?;
        if let Some((a, b, c, d)) = self.workspace {
            let edge = vec![(a, c), (b, c), (b, d), (a, d), (a, c)];
            chart
                .draw_series(std::iter::once(PathElement::new(edge, BLACK.stroke_width(2))))
                .map_err(DrawError::of)?;
        }
        Ok(())
    }

    /// Draws the start: a blue cross with the heading as a purple triangle ahead of it.
    pub fn draw_start<DB: DrawingBackend>(&self, chart: &mut WorldChart<'_, DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let Some((sx, sy, yaw)) = self.start else { return Ok(()) };
        let (xr, yr) = (chart.x_range(), chart.y_range());
        let (x0, x1, y0, y1) = (xr.start, xr.end, yr.start, yr.end);
        let l = 0.025 * (x1 - x0).max(y1 - y0);
        let (s, c) = yaw.sin_cos();
        let tip = (sx + 2.2 * l * c, sy + 2.2 * l * s);
        let base = (sx + 0.9 * l * c, sy + 0.9 * l * s);
        let tri = vec![
            tip,
            (base.0 - 0.5 * l * s, base.1 + 0.5 * l * c),
            (base.0 + 0.5 * l * s, base.1 - 0.5 * l * c),
        ];
        chart.draw_series(std::iter::once(Polygon::new(tri, PURPLE.filled()))).map_err(DrawError::of)?;
        chart
            .draw_series(std::iter::once(Cross::new((sx, sy), 7, BLUE.stroke_width(3))))
            .map_err(DrawError::of)?;
        Ok(())
    }
}

/// Widens the data range so a metre has the same length on both axes of a
/// `plot_w` x `plot_h` pixel plot; `pad` is a fraction of the larger side.
pub fn equal_aspect(b: (f64, f64, f64, f64), plot_w: f64, plot_h: f64, pad: f64) -> ((f64, f64), (f64, f64)) {
    let p = pad * (b.1 - b.0).max(b.3 - b.2);
    let (mut x0, mut x1, mut y0, mut y1) = (b.0 - p, b.1 + p, b.2 - p, b.3 + p);
    let (w, h) = (x1 - x0, y1 - y0);
    let target = plot_w / plot_h;
    if w / h < target {
        let extra = (h * target - w) / 2.0;
        x0 -= extra;
        x1 += extra;
    } else {
        let extra = (w / target - h) / 2.0;
        y0 -= extra;
        y1 += extra;
    }
    ((x0, x1), (y0, y1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_values_name_the_field() {
        let mut w = World { workspace: Some((0.0, 1.0, 0.0, 1.0)), ..World::default() };
        assert!(w.validate("world").is_ok());
        w.walls.push(Wall { x1: 0.0, y1: 0.0, x2: f64::NAN, y2: 1.0, thickness: 0.1 });
        match w.validate("world") {
            Err(VizError::Input { field, .. }) => assert_eq!(field, "world.walls[0].x2"),
            other => panic!("{other:?}"),
        }
        let bad = World { workspace: Some((1.0, 0.0, 0.0, 1.0)), ..World::default() };
        assert!(bad.validate("world").is_err());
    }

    #[test]
    fn bounds_fit_the_contents_without_a_workspace() {
        let w = World { cylinders: vec![Disc { x: 2.0, y: -1.0, radius: 0.2 }], ..World::default() };
        assert_eq!(w.bounds(&[(0.0, 0.0)]), (-0.5, 2.5, -1.5, 0.5));
        let ((x0, x1), (y0, y1)) = equal_aspect((0.0, 2.0, 0.0, 1.0), 200.0, 200.0, 0.0);
        assert!(((x1 - x0) - (y1 - y0)).abs() < 1e-12);
    }

    #[test]
    fn the_capsule_of_a_wall_is_its_thickness_wide() {
        let pts = capsule((0.0, 0.0), (1.0, 0.0), 0.05);
        let ymax = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let xmax = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        assert!((ymax - 0.05).abs() < 1e-9 && (xmax - 1.05).abs() < 1e-9);
    }
}
