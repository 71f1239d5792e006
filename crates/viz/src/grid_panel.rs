//! Grid-map panels like the paper's "path steps" figure: environment | G | g side by
//! side, each with axes in metres, and a colour scale.
//!
//! G and g are drawn in the driving-car perspective: heading up (body x up, body y to the
//! left, so the horizontal axis is "right of the heading"), the robot at the centre of G,
//! with a red heading arrow. Colours are a diverging map centred at zero with a fixed
//! scale: -1 blue (target valley), 0 white, +1 red (obstacle hills).

use crate::figure::{self, Area, Figure};
use crate::world::{equal_aspect, World, WorldChart};
use crate::{DrawError, FigureFiles, VizError};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// The environment panel: the world, the vehicle's path so far and its pose.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PanelEnv {
    /// The world at this step (moving obstacles where they are now).
    pub world: World,
    /// Path so far (m).
    pub path: Vec<(f64, f64)>,
    /// Current pose (x m, y m, yaw rad).
    pub pose: (f64, f64, f64),
}

/// Input of [`write_grid_panel`].
#[derive(Debug, Clone, PartialEq)]
pub struct GridPanel<'a> {
    /// Title above the panels (e.g. "step 120").
    pub title: String,
    /// Cells per side of G.
    pub n: usize,
    /// G, n * n row-major, i along body x (forward), j along body y (left).
    pub grid: &'a [f32],
    /// Cells per side of g.
    pub m: usize,
    /// g, m * m row-major, same orientation.
    pub features: &'a [f32],
    /// Side of the square G covers (m), centred on the vehicle.
    pub coverage_m: f64,
    /// The environment panel, when the world is known.
    pub env: Option<PanelEnv>,
}

const PANEL: u32 = 420;
const BAR: u32 = 90;
const TOP: u32 = 36;

/// Diverging colour for v in [-1, 1]: blue - white - red.
pub fn diverging(v: f32) -> RGBColor {
    let v = if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 };
    let a = v.abs();
    let fade = |c: f32| (255.0 * (1.0 - a) + c * a).round() as u8;
    if v >= 0.0 {
        RGBColor(fade(200.0), fade(20.0), fade(30.0))
    } else {
        RGBColor(fade(30.0), fade(60.0), fade(200.0))
    }
}

fn check(field: &str, ok: bool, message: &str) -> Result<(), VizError> {
    if ok {
        Ok(())
    } else {
        Err(VizError::input(field, message))
    }
}

impl Figure for GridPanel<'_> {
    fn validate(&self) -> Result<(), VizError> {
        check("n", self.n > 0 && self.grid.len() == self.n * self.n, "grid must hold n * n values")?;
        check("m", self.m > 0 && self.features.len() == self.m * self.m, "features must hold m * m values")?;
        check("coverage_m", self.coverage_m.is_finite() && self.coverage_m > 0.0, "must be finite and > 0")?;
        if let Some(env) = &self.env {
            env.world.validate("env.world")?;
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        let panels = if self.env.is_some() { 3 } else { 2 };
        (panels * PANEL + BAR, TOP + PANEL)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let font = ("sans-serif", 18).into_font().color(&BLACK);
        root.draw_text(&self.title, &font, (14, 10)).map_err(DrawError::of)?;
        let (_, body) = root.split_vertically(TOP);
        let at = |x: i32| body.clone().shrink((x as u32, 0), (PANEL, PANEL));
        let mut x = 0;
        if let Some(env) = &self.env {
            draw_env(&at(x), env, self.coverage_m)?;
            x += PANEL as i32;
        }
        draw_heat(&at(x), self.grid, self.n, self.coverage_m, &format!("G ({0} x {0})", self.n))?;
        draw_heat(
            &at(x + PANEL as i32),
            self.features,
            self.m,
            self.coverage_m,
            &format!("g ({0} x {0})", self.m),
        )?;
        draw_scale(&at(x + 2 * PANEL as i32))
    }
}

/// Writes `<stem>.png` and `<stem>.svg`.
pub fn write_grid_panel(panel: &GridPanel<'_>, stem: &Path) -> Result<FigureFiles, VizError> {
    figure::write(panel, stem)
}

fn chart<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    caption: &str,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<WorldChart<'a, DB>, DrawError>
where
    DB::ErrorType: 'static,
{
    ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 14))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(44)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(DrawError::of)
}

fn mesh<DB: DrawingBackend>(c: &mut WorldChart<'_, DB>, x: &str, y: &str) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    c.configure_mesh()
        .disable_mesh()
        .x_desc(x)
        .y_desc(y)
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&|v| crate::curves::tick_label(*v))
        .y_label_formatter(&|v| crate::curves::tick_label(*v))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(DrawError::of)
}

/// Heat map of a k x k grid in body metres, heading up: cell (i, j) spans body x
/// [i c - h, (i + 1) c - h] upward and body y [j c - h, (j + 1) c - h] to the left.
fn draw_heat<DB: DrawingBackend>(
    area: &Area<DB>,
    v: &[f32],
    k: usize,
    side: f64,
    caption: &str,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let h = side / 2.0;
    let mut c = chart(area, caption, (-h, h), (-h, h))?;
    mesh(&mut c, "right of heading (m)", "ahead (m)")?;
    let cell = side / k as f64;
    let cells = (0..k).flat_map(|i| (0..k).map(move |j| (i, j))).map(|(i, j)| {
        let (x0, y0) = (h - (j + 1) as f64 * cell, i as f64 * cell - h);
        Rectangle::new([(x0, y0), (x0 + cell, y0 + cell)], diverging(v[i * k + j]).filled())
    });
    c.draw_series(cells).map_err(DrawError::of)?;
    let len = side / 8.0;
    c.draw_series([
        PathElement::new(vec![(0.0, 0.0), (0.0, len)], RED.stroke_width(3)).into_dyn(),
        Polygon::new(vec![(-0.04 * side, len), (0.04 * side, len), (0.0, len + 0.06 * side)], RED.filled())
            .into_dyn(),
    ])
    .map_err(DrawError::of)?;
    Ok(())
}

fn draw_env<DB: DrawingBackend>(area: &Area<DB>, env: &PanelEnv, coverage: f64) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let mut pts = env.path.clone();
    pts.push((env.pose.0, env.pose.1));
    let (x, y) = equal_aspect(env.world.bounds(&pts), 1.0, 1.0, 0.02);
    let mut c = chart(area, "environment", x, y)?;
    mesh(&mut c, "x (m)", "y (m)")?;
    env.world.draw_on(&mut c)?;
    if env.path.len() > 1 {
        c.draw_series(std::iter::once(PathElement::new(
            env.path.clone(),
            RGBColor(40, 90, 230).stroke_width(2),
        )))
        .map_err(DrawError::of)?;
    }
    env.world.draw_start(&mut c)?;
    let (px, py, yaw) = env.pose;
    let (sn, cs) = yaw.sin_cos();
    let hh = coverage / 2.0;
    let corner = |a: f64, b: f64| (px + cs * a - sn * b, py + sn * a + cs * b);
    let square = vec![corner(hh, hh), corner(hh, -hh), corner(-hh, -hh), corner(-hh, hh), corner(hh, hh)];
    let len = 0.05 * (x.1 - x.0);
    c.draw_series([
        PathElement::new(square, RGBColor(200, 120, 0).stroke_width(1)).into_dyn(),
        PathElement::new(vec![(px, py), (px + len * cs, py + len * sn)], RED.stroke_width(3)).into_dyn(),
        Cross::new((px, py), 6, BLACK.stroke_width(2)).into_dyn(),
    ])
    .map_err(DrawError::of)?;
    Ok(())
}

/// The colour scale: -1 (blue, target valley) to +1 (red, obstacle hills).
fn draw_scale<DB: DrawingBackend>(area: &Area<DB>) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let (top, bottom, left, right) = (30i32, PANEL as i32 - 42, 14i32, 34i32);
    let n = bottom - top;
    for k in 0..n {
        let v = 1.0 - 2.0 * k as f32 / n as f32;
        area.draw(&Rectangle::new([(left, top + k), (right, top + k + 1)], diverging(v).filled()))
            .map_err(DrawError::of)?;
    }
    area.draw(&Rectangle::new([(left, top), (right, bottom)], BLACK.stroke_width(1)))
        .map_err(DrawError::of)?;
    let font = ("sans-serif", 12).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    for (v, label) in [(1.0, "+1"), (0.0, "0"), (-1.0, "-1")] {
        let y = top + ((1.0 - v) / 2.0 * n as f64).round() as i32;
        area.draw(&PathElement::new(vec![(right, y), (right + 4, y)], BLACK)).map_err(DrawError::of)?;
        area.draw(&Text::new(label, (right + 7, y), font.clone())).map_err(DrawError::of)?;
    }
    let title = ("sans-serif", 12).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Bottom));
    area.draw(&Text::new("G, g", (left - 4, top - 8), title)).map_err(DrawError::of)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Disc, Wall};

    #[test]
    fn diverging_is_centred_at_zero() {
        assert_eq!(diverging(0.0), RGBColor(255, 255, 255));
        let r = diverging(1.0);
        assert!(r.0 > r.2);
        let b = diverging(-1.0);
        assert!(b.2 > b.0);
    }

    #[test]
    fn writes_png_and_svg_with_axes() {
        let dir = std::env::temp_dir().join(format!("trinav_viz_grid_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let n = 16;
        let grid: Vec<f32> = (0..n * n).map(|k| ((k % n) as f32 / n as f32) * 2.0 - 1.0).collect();
        let feats = vec![0.5f32; 4];
        let world = World {
            cylinders: vec![Disc { x: 1.0, y: 0.5, radius: 0.2 }],
            walls: vec![Wall { x1: -1.0, y1: 1.0, x2: 1.0, y2: 1.0, thickness: 0.1 }],
            targets: vec![Disc { x: 2.0, y: 2.0, radius: 0.1 }],
            start: Some((0.0, 0.0, 0.0)),
            ..World::default()
        };
        let env = PanelEnv { world, path: vec![(0.0, 0.0), (0.3, 0.1)], pose: (0.3, 0.1, 0.3) };
        let p = GridPanel {
            title: "step 1".into(),
            n,
            grid: &grid,
            m: 2,
            features: &feats,
            coverage_m: 2.0,
            env: Some(env),
        };
        let files = write_grid_panel(&p, &dir.join("panel")).unwrap();
        assert_eq!(&std::fs::read(&files.png).unwrap()[1..4], b"PNG");
        let svg = std::fs::read_to_string(&files.svg).unwrap();
        assert!(svg.contains("ahead (m)") && svg.contains("x (m)") && svg.contains("+1"), "axes and scale");
        let bad = GridPanel { n: 3, ..p };
        assert!(write_grid_panel(&bad, &dir.join("bad")).is_err());
    }
}
