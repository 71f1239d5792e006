//! World renders and trajectories: a [`World`] with any number of trajectories overlaid
//! (the paper's test-environment and path-comparison figures), optional heading arrows
//! coloured by yaw with a colour bar, and a legend in a strip below the plot, so it never
//! covers a path's end.
//!
//! Heading arrows use a viridis-like map over [-pi, pi] (-pi purple, pi yellow, the
//! paper's convention).

use crate::figure::{self, Area, Figure};
use crate::legend::{self, LegendItem, Mark};
use crate::world::{equal_aspect, World, TAB10};
use crate::{DrawError, FigureFiles, VizError};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::PI;
use std::path::Path;

/// One trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Legend name, e.g. `PPO-WithMap-WithSshape` (empty = no legend entry).
    pub name: String,
    /// Poses `(x m, y m, yaw rad)` in time order.
    pub poses: Vec<(f64, f64, f64)>,
}

impl Trajectory {
    /// A trajectory of positions only (yaw 0; for figures without heading arrows).
    pub fn of_points(name: impl Into<String>, points: &[(f64, f64)]) -> Self {
        Trajectory { name: name.into(), poses: points.iter().map(|&(x, y)| (x, y, 0.0)).collect() }
    }
}

/// Figure options.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryConfig {
    /// Image width in pixels (default: `1000`).
    pub width: u32,
    /// Image height in pixels; `None` follows the world's aspect ratio (default: `None`).
    pub height: Option<u32>,
    /// Title above the plot (default: `"Trajectories"`).
    pub title: String,
    /// Draw a heading arrow every this many poses; 0 draws none and no colour bar
    /// (default: `10`).
    pub arrow_every: usize,
    /// Arrow length (m); `None` = 2.5 % of the larger workspace side (default: `None`).
    pub arrow_length_m: Option<f64>,
    /// Font size of labels and legend in pixels (default: `14`).
    pub font_px: u32,
}

impl Default for TrajectoryConfig {
    fn default() -> Self {
        TrajectoryConfig {
            width: 1000,
            height: None,
            title: "Trajectories".into(),
            arrow_every: 10,
            arrow_length_m: None,
            font_px: 14,
        }
    }
}

/// A world with trajectories: what [`write_trajectories`] draws.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFigure<'a> {
    /// The world under the paths.
    pub world: &'a World,
    /// The paths.
    pub trajectories: &'a [Trajectory],
    /// Options.
    pub cfg: &'a TrajectoryConfig,
}

/// Anchors of matplotlib's viridis at 0, 1/8, ..., 1.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// Viridis-like colour of a value in [0, 1] (clamped; NaN gives the low end).
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let i = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour of a heading: yaw wrapped to [-pi, pi], -pi purple, pi yellow.
pub fn yaw_color(yaw: f64) -> RGBColor {
    let w = (yaw + PI).rem_euclid(2.0 * PI) - PI;
    // rem_euclid maps +pi to -pi; keep +pi yellow as the paper's colour bar shows.
    let w = if yaw.is_finite() && (yaw - PI).abs() < 1e-12 { PI } else { w };
    viridis((w + PI) / (2.0 * PI))
}

/// Line colours for the methods: the series palette without its red, gray and olive, which
/// the obstacles and the movement ranges use, and black.
const LINE_COLORS: [RGBColor; 8] =
    [TAB10[0], TAB10[1], TAB10[2], TAB10[4], TAB10[5], TAB10[6], TAB10[9], BLACK];

const COLORBAR_W: u32 = 110;
const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 40;
const Y_LABEL_AREA: u32 = 55;
const CAPTION_H: u32 = 36;

impl TrajectoryFigure<'_> {
    fn colorbar_w(&self) -> u32 {
        if self.cfg.arrow_every > 0 {
            COLORBAR_W
        } else {
            0
        }
    }

    fn legend_items(&self) -> Vec<LegendItem> {
        let lines = self.trajectories.iter().enumerate().filter(|(_, t)| !t.name.is_empty());
        let mut v: Vec<LegendItem> =
            lines.map(|(i, t)| LegendItem::new(t.name.clone(), Mark::Line(line_color(i)))).collect();
        v.extend(self.world.legend());
        v
    }

    fn legend_h(&self) -> u32 {
        legend::height(&self.legend_items(), self.cfg.width, self.cfg.font_px)
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let pts: Vec<(f64, f64)> =
            self.trajectories.iter().flat_map(|t| t.poses.iter().map(|p| (p.0, p.1))).collect();
        self.world.bounds(&pts)
    }
}

fn line_color(i: usize) -> RGBColor {
    LINE_COLORS[i % LINE_COLORS.len()]
}

fn arrow(x: f64, y: f64, yaw: f64, len: f64) -> PathElement<(f64, f64)> {
    let tip = (x + len * yaw.cos(), y + len * yaw.sin());
    let head = 0.35 * len;
    let l = (tip.0 - head * (yaw - 0.5).cos(), tip.1 - head * (yaw - 0.5).sin());
    let r = (tip.0 - head * (yaw + 0.5).cos(), tip.1 - head * (yaw + 0.5).sin());
    PathElement::new(vec![(x, y), tip, l, tip, r], yaw_color(yaw).stroke_width(2))
}

impl Figure for TrajectoryFigure<'_> {
    fn validate(&self) -> Result<(), VizError> {
        let cfg = self.cfg;
        if !(200..=10_000).contains(&cfg.width) {
            return Err(VizError::input(
                "config.width",
                format!("must be in [200, 10000] px, got {}", cfg.width),
            ));
        }
        if let Some(h) = cfg.height.filter(|h| !(200..=10_000).contains(h)) {
            return Err(VizError::input("config.height", format!("must be in [200, 10000] px, got {h}")));
        }
        if let Some(l) = cfg.arrow_length_m.filter(|l| !(l.is_finite() && *l > 0.0)) {
            return Err(VizError::input("config.arrow_length_m", format!("must be finite and > 0, got {l}")));
        }
        self.world.validate("world")?;
        for (i, t) in self.trajectories.iter().enumerate() {
            if t.poses.is_empty() {
                return Err(VizError::input(
                    format!("trajectories[{i}].poses"),
                    format!("`{}` has no poses", t.name),
                ));
            }
            if let Some(k) =
                t.poses.iter().position(|p| !(p.0.is_finite() && p.1.is_finite() && p.2.is_finite()))
            {
                return Err(VizError::input(
                    format!("trajectories[{i}].poses[{k}]"),
                    format!("`{}`: pose must be finite, got {:?}", t.name, t.poses[k]),
                ));
            }
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        let w = self.cfg.width;
        let h = self.cfg.height.unwrap_or_else(|| {
            let (x0, x1, y0, y1) = self.bounds();
            let plot_w = w.saturating_sub(self.colorbar_w() + 2 * MARGIN + Y_LABEL_AREA) as f64;
            let plot_h = plot_w * 1.06 * (y1 - y0) / (x1 - x0);
            let chrome = CAPTION_H + 2 * MARGIN + X_LABEL_AREA + self.legend_h();
            (plot_h as u32 + chrome).clamp(200, 10_000)
        });
        (w, h)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let (w, h) = root.dim_in_pixel();
        let px = self.cfg.font_px;
        let legend_h = self.legend_h();
        let (top, strip) = root.split_vertically(h - legend_h);
        let (main, bar) = top.split_horizontally(w - self.colorbar_w());
        let plot_w = (w - self.colorbar_w()).saturating_sub(2 * MARGIN + Y_LABEL_AREA).max(10) as f64;
        let plot_h = (h - legend_h).saturating_sub(2 * MARGIN + X_LABEL_AREA + CAPTION_H).max(10) as f64;
        let ((x0, x1), (y0, y1)) = equal_aspect(self.bounds(), plot_w, plot_h, 0.03);
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.cfg.title, ("sans-serif", px + 6))
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(DrawError::of)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(215, 215, 215))
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", px))
            .draw()
            .map_err(DrawError::of)?;
        self.world.draw_on(&mut chart)?;
        let (a, b, c, d) = self.world.bounds(&[]);
        let span = (b - a).max(d - c);
        let arrow_len = self.cfg.arrow_length_m.unwrap_or(0.025 * span);
        for (i, t) in self.trajectories.iter().enumerate() {
            let pts: Vec<(f64, f64)> = t.poses.iter().map(|p| (p.0, p.1)).collect();
            chart
                .draw_series(std::iter::once(PathElement::new(pts, line_color(i).stroke_width(2))))
                .map_err(DrawError::of)?;
            if self.cfg.arrow_every > 0 {
                let arrows = t
                    .poses
                    .iter()
                    .step_by(self.cfg.arrow_every)
                    .map(|&(x, y, yaw)| arrow(x, y, yaw, arrow_len));
                chart.draw_series(arrows).map_err(DrawError::of)?;
            }
        }
        self.world.draw_start(&mut chart)?;
        legend::draw(&strip, &self.legend_items(), px)?;
        if self.cfg.arrow_every > 0 {
            draw_colorbar(&bar, h - legend_h)?;
        }
        Ok(())
    }
}

/// A vertical yaw colour bar, -pi at the bottom (purple) to pi at the top (yellow).
fn draw_colorbar<DB: DrawingBackend>(area: &Area<DB>, h: u32) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let top = (MARGIN + CAPTION_H + 10) as i32;
    let bottom = h.saturating_sub(MARGIN + X_LABEL_AREA) as i32;
    let (left, right) = (10i32, 35i32);
    let n = (bottom - top).max(1);
    for k in 0..n {
        let c = viridis(1.0 - k as f64 / n as f64);
        area.draw(&Rectangle::new([(left, top + k), (right, top + k + 1)], c.filled()))
            .map_err(DrawError::of)?;
    }
    area.draw(&Rectangle::new([(left, top), (right, bottom)], BLACK.stroke_width(1)))
        .map_err(DrawError::of)?;
    let font = ("sans-serif", 14).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    for (v, label) in [(PI, "π"), (PI / 2.0, "π/2"), (0.0, "0"), (-PI / 2.0, "-π/2"), (-PI, "-π")] {
        let y = bottom - (((v + PI) / (2.0 * PI)) * n as f64).round() as i32;
        area.draw(&PathElement::new(vec![(right, y), (right + 5, y)], BLACK)).map_err(DrawError::of)?;
        area.draw(&Text::new(label, (right + 8, y), font.clone())).map_err(DrawError::of)?;
    }
    let title = ("sans-serif", 14).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Bottom));
    area.draw(&Text::new("yaw (rad)", (left - 5, top - 8), title)).map_err(DrawError::of)?;
    Ok(())
}

/// Writes `<out_stem>.png` and `<out_stem>.svg`: the world, every trajectory as a
/// polyline, heading arrows coloured by yaw with a colour bar (unless `arrow_every` is
/// 0), and a legend strip below the plot. Invalid input gives [`VizError::Input`]
/// naming the field; nothing is written then.
pub fn write_trajectories(
    world: &World,
    trajectories: &[Trajectory],
    cfg: &TrajectoryConfig,
    out_stem: &Path,
) -> Result<FigureFiles, VizError> {
    figure::write(&TrajectoryFigure { world, trajectories, cfg }, out_stem)
}

/// A world render (no heading arrows) `width` pixels wide, its height following the
/// world's aspect ratio: the test-environment figure, with any trajectories.
pub fn write_world(
    world: &World,
    trajectories: &[Trajectory],
    title: &str,
    width: u32,
    out_stem: &Path,
) -> Result<FigureFiles, VizError> {
    let cfg = TrajectoryConfig {
        width,
        title: title.to_string(),
        arrow_every: 0,
        font_px: 13,
        ..Default::default()
    };
    write_trajectories(world, trajectories, &cfg, out_stem)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Disc, MovingDisc, Wall};
    use std::path::PathBuf;

    fn png_size(path: &Path) -> (u32, u32) {
        let b = std::fs::read(path).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&b[12..16], b"IHDR");
        let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
        let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
        (w, h)
    }

    fn world() -> World {
        World {
            workspace: Some((-2.5, 2.5, -2.5, 2.5)),
            start: Some((0.0, 0.0, 0.0)),
            targets: vec![Disc { x: 2.1, y: 0.0, radius: 0.1 }],
            cylinders: vec![Disc { x: 1.0, y: 0.2, radius: 0.2 }],
            walls: vec![Wall { x1: -1.0, y1: 1.5, x2: 0.5, y2: 1.5, thickness: 0.1 }],
            moving: vec![MovingDisc {
                at: Disc { x: 0.0, y: -1.0, radius: 0.2 },
                range: vec![(-1.0, -1.0), (1.0, -1.0)],
            }],
        }
    }

    fn trajs() -> Vec<Trajectory> {
        let a = (0..60)
            .map(|i| (i as f64 * 0.035, 0.3 * (i as f64 * 0.1).sin(), 0.3 * (i as f64 * 0.1).cos()))
            .collect();
        let b = (0..40).map(|i| (i as f64 * 0.05, -0.01 * i as f64, -0.2)).collect();
        vec![
            Trajectory { name: "PPO-WithMap-WithSshape".into(), poses: a },
            Trajectory { name: "MPC".into(), poses: b },
        ]
    }

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("trinav-viz-traj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn writes_png_and_svg_with_legend() {
        let cfg = TrajectoryConfig { width: 640, height: Some(520), ..Default::default() };
        let files = write_trajectories(&world(), &trajs(), &cfg, &tmp("paths")).unwrap();
        assert_eq!(png_size(&files.png), (640, 520));
        assert!(std::fs::metadata(&files.png).unwrap().len() > 5_000);
        let svg = std::fs::read_to_string(&files.svg).unwrap();
        assert!(svg.contains("PPO-WithMap-WithSshape"));
        assert!(svg.contains("MPC"));
        assert!(svg.contains("yaw (rad)"));
        assert!(svg.contains("moving obstacle") && svg.contains("start"), "the legend explains the world");
        // Without arrows: no colour bar, height from the aspect ratio.
        let plain = TrajectoryConfig { width: 400, arrow_every: 0, ..Default::default() };
        let files = write_trajectories(&world(), &trajs(), &plain, &tmp("plain")).unwrap();
        let (w, h) = png_size(&files.png);
        assert_eq!(w, 400);
        assert!(h > 400, "square world plus title and legend: {h}");
        assert!(!std::fs::read_to_string(&files.svg).unwrap().contains("yaw (rad)"));
    }

    #[test]
    fn yaw_colours_follow_the_papers_convention() {
        // -pi purple, +pi yellow, continuous in between.
        assert_eq!(yaw_color(-PI), RGBColor(68, 1, 84));
        assert_eq!(yaw_color(PI), RGBColor(253, 231, 37));
        assert_eq!(yaw_color(0.0), RGBColor(33, 144, 141));
        // Wrapping: 2 pi + 0 is the colour of 0.
        assert_eq!(yaw_color(2.0 * PI), yaw_color(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    #[test]
    fn invalid_input_names_the_field() {
        let cfg = TrajectoryConfig::default();
        let stem = tmp("bad");
        let field = |r: Result<FigureFiles, VizError>| match r {
            Err(VizError::Input { field, .. }) => field,
            other => panic!("expected an input error, got {other:?}"),
        };
        let mut t = trajs();
        t[1].poses[3].2 = f64::NAN;
        assert_eq!(field(write_trajectories(&world(), &t, &cfg, &stem)), "trajectories[1].poses[3]");
        let mut t = trajs();
        t[0].poses.clear();
        assert_eq!(field(write_trajectories(&world(), &t, &cfg, &stem)), "trajectories[0].poses");
        let mut w = world();
        w.moving[0].at.radius = f64::INFINITY;
        assert_eq!(field(write_trajectories(&w, &trajs(), &cfg, &stem)), "world.moving[0].at.radius");
        let mut w = world();
        w.workspace = Some((1.0, 1.0, 0.0, 1.0));
        assert_eq!(field(write_trajectories(&w, &trajs(), &cfg, &stem)), "world.workspace");
        let small = TrajectoryConfig { width: 0, ..Default::default() };
        assert_eq!(field(write_trajectories(&world(), &trajs(), &small, &stem)), "config.width");
        assert!(!stem.with_extension("png").exists());
    }
}
