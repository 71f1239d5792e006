//! Grouped bar charts with whiskers: energy per method with ± std error bars, success rate
//! per method per level with 95 % interval whiskers, and the like.
//!
//! Layout: the x axis holds the groups (e.g. congestion levels); inside each group one bar
//! per series (e.g. method), in series order, with a legend naming the series. Whiskers are
//! absolute bounds (`low`, `high`) in the value's unit, so asymmetric intervals such as
//! Wilson's draw as they are.

use crate::figure::{self, Area, Figure};
use crate::legend::{self, LegendItem, Mark};
use crate::world::TAB10;
use crate::{DrawError, FigureFiles, VizError};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A whisker from `low` to `high` (absolute values, same unit as the bar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Whisker {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Whisker {
    /// `value ± half_width`, e.g. mean ± std.
    pub fn symmetric(value: f64, half_width: f64) -> Whisker {
        Whisker { low: value - half_width, high: value + half_width }
    }
}

/// One series: a value per group, drawn in one colour with one legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct BarSeries {
    /// Legend name, e.g. `MPC`.
    pub name: String,
    /// One value per group; `None` leaves the slot empty (no data for that cell).
    pub values: Vec<Option<f64>>,
    /// Optional whiskers, one per group (same length as `values`), `None` for none.
    pub whiskers: Vec<Option<Whisker>>,
}

/// A grouped bar chart.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    /// Title above the plot.
    pub title: String,
    /// Label of the value axis, with unit, e.g. `energy (J)`.
    pub y_label: String,
    /// Group names along the x axis, e.g. `["none", "low", "moderate", "high"]`.
    pub groups: Vec<String>,
    /// The series; each has one value per group.
    pub series: Vec<BarSeries>,
}

/// Figure options.
#[derive(Debug, Clone, PartialEq)]
pub struct BarConfig {
    /// Image width in pixels (default: `900`).
    pub width: u32,
    /// Image height in pixels (default: `550`).
    pub height: u32,
    /// Lower end of the value axis; `None` = min(0, data) (default: `None`).
    pub y_min: Option<f64>,
    /// Upper end of the value axis; `None` = 110 % of the largest value or whisker
    /// (default: `None`). Success rates read best with `Some(100.0)` or `Some(1.0)`.
    pub y_max: Option<f64>,
}

impl Default for BarConfig {
    fn default() -> Self {
        BarConfig { width: 900, height: 550, y_min: None, y_max: None }
    }
}

/// One colour per series, in order.
const COLORS: [RGBColor; 10] = TAB10;

/// Checks the chart and the options; the error names the first offending field.
pub fn validate(chart: &BarChart, cfg: &BarConfig) -> Result<(), VizError> {
    if cfg.width < 200 || cfg.width > 10_000 {
        return Err(VizError::input(
            "config.width",
            format!("must be in [200, 10000] px, got {}", cfg.width),
        ));
    }
    if cfg.height < 200 || cfg.height > 10_000 {
        return Err(VizError::input(
            "config.height",
            format!("must be in [200, 10000] px, got {}", cfg.height),
        ));
    }
    for (name, v) in [("config.y_min", cfg.y_min), ("config.y_max", cfg.y_max)] {
        if let Some(v) = v {
            if !v.is_finite() {
                return Err(VizError::input(name, format!("must be finite, got {v}")));
            }
        }
    }
    if let (Some(lo), Some(hi)) = (cfg.y_min, cfg.y_max) {
        if lo >= hi {
            return Err(VizError::input("config.y_max", format!("must exceed y_min {lo}, got {hi}")));
        }
    }
    if chart.groups.is_empty() {
        return Err(VizError::input("groups", "at least one group is needed"));
    }
    if chart.series.is_empty() {
        return Err(VizError::input("series", "at least one series is needed"));
    }
    let n = chart.groups.len();
    for (i, s) in chart.series.iter().enumerate() {
        if s.values.len() != n {
            return Err(VizError::input(
                format!("series[{i}].values"),
                format!("`{}` has {} values for {n} groups", s.name, s.values.len()),
            ));
        }
        if !s.whiskers.is_empty() && s.whiskers.len() != n {
            return Err(VizError::input(
                format!("series[{i}].whiskers"),
                format!(
                    "`{}` has {} whiskers for {n} groups (give none or one per group)",
                    s.name,
                    s.whiskers.len()
                ),
            ));
        }
        for (g, v) in s.values.iter().enumerate() {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(VizError::input(
                        format!("series[{i}].values[{g}]"),
                        format!("`{}`: must be finite, got {v}", s.name),
                    ));
                }
            }
        }
        for (g, w) in s.whiskers.iter().enumerate() {
            if let Some(w) = w {
                if !(w.low.is_finite() && w.high.is_finite()) || w.low > w.high {
                    return Err(VizError::input(
                        format!("series[{i}].whiskers[{g}]"),
                        format!("`{}`: need finite low <= high, got {w:?}", s.name),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The value-axis range: configured ends, else min(0, data) .. 110 % of the data.
fn y_range(chart: &BarChart, cfg: &BarConfig) -> (f64, f64) {
    let mut lo = 0.0f64;
    let mut hi = f64::NEG_INFINITY;
    for s in &chart.series {
        for v in s.values.iter().flatten() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        for w in s.whiskers.iter().flatten() {
            lo = lo.min(w.low);
            hi = hi.max(w.high);
        }
    }
    let lo = cfg.y_min.unwrap_or(if lo < 0.0 { lo * 1.1 } else { 0.0 });
    let mut hi = cfg.y_max.unwrap_or(if hi.is_finite() && hi > 0.0 { hi * 1.1 } else { lo + 1.0 });
    if hi <= lo {
        hi = lo + 1.0;
    }
    (lo, hi)
}

struct BarFigure<'a> {
    chart: &'a BarChart,
    cfg: &'a BarConfig,
}

impl Figure for BarFigure<'_> {
    fn validate(&self) -> Result<(), VizError> {
        validate(self.chart, self.cfg)
    }

    fn size(&self) -> (u32, u32) {
        (self.cfg.width, self.cfg.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        draw(root, self.chart, self.cfg)
    }
}

fn draw<DB: DrawingBackend>(root: &Area<DB>, chart: &BarChart, cfg: &BarConfig) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let (y0, y1) = y_range(chart, cfg);
    let n_groups = chart.groups.len();
    let n_series = chart.series.len();
    let body = root.titled(&chart.title, ("sans-serif", 22)).map_err(DrawError::of)?;
    // Legend rows above the plot, so it never hides a bar.
    let items: Vec<LegendItem> = chart
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| LegendItem::new(s.name.clone(), Mark::Box(COLORS[i % COLORS.len()])))
        .collect();
    let (w, _) = body.dim_in_pixel();
    let (strip, plot) = body.split_vertically(legend::height(&items, w, 14));
    legend::draw(&strip, &items, 14)?;

    let mut ctx = ChartBuilder::on(&plot)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..n_groups as f64, y0..y1)
        .map_err(DrawError::of)?;
    ctx.configure_mesh()
        .disable_x_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(DrawError::of)?;

    // Bars fill 80 % of each group's width.
    let slot = 0.8 / n_series as f64;
    let base = y0.max(0.0).min(y1);
    for (i, s) in chart.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let bars = s.values.iter().enumerate().filter_map(|(g, v)| {
            v.map(|v| {
                let x0 = g as f64 + 0.1 + i as f64 * slot;
                Rectangle::new([(x0, base), (x0 + 0.9 * slot, v)], color.filled())
            })
        });
        ctx.draw_series(bars).map_err(DrawError::of)?;
        let whiskers = s.whiskers.iter().enumerate().filter_map(|(g, w)| {
            w.map(|w| {
                let xc = g as f64 + 0.1 + (i as f64 + 0.45) * slot;
                let cap = 0.25 * slot;
                PathElement::new(
                    vec![
                        (xc - cap, w.low),
                        (xc + cap, w.low),
                        (xc, w.low),
                        (xc, w.high),
                        (xc - cap, w.high),
                        (xc + cap, w.high),
                    ],
                    BLACK.stroke_width(2),
                )
            })
        });
        ctx.draw_series(whiskers).map_err(DrawError::of)?;
    }

    // Group names under the axis, centred on each group (drawn on the root, outside the
    // clipped plotting area).
    let font = ("sans-serif", 15).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
    for (g, name) in chart.groups.iter().enumerate() {
        let (px, py) = ctx.backend_coord(&(g as f64 + 0.5, y0));
        root.draw(&Text::new(name.clone(), (px, py + 8), font.clone())).map_err(DrawError::of)?;
    }

    Ok(())
}

/// Writes `<out_stem>.png` and `<out_stem>.svg`. The parent directory must exist. Invalid
/// input gives [`VizError::Input`] naming the field; nothing is written then.
pub fn write_bars(chart: &BarChart, cfg: &BarConfig, out_stem: &Path) -> Result<FigureFiles, VizError> {
    figure::write(&BarFigure { chart, cfg }, out_stem)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn png_size(path: &Path) -> (u32, u32) {
        let b = std::fs::read(path).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&b[12..16], b"IHDR");
        (u32::from_be_bytes([b[16], b[17], b[18], b[19]]), u32::from_be_bytes([b[20], b[21], b[22], b[23]]))
    }

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("trinav-viz-bars-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// Success per method per level with asymmetric (Wilson-like) whiskers.
    fn success_chart() -> BarChart {
        let levels = ["none", "low", "moderate", "high"];
        let series =
            [("PPO-WithMap-WithSshape", [100.0, 97.0, 92.0, 83.0]), ("MPC", [100.0, 92.0, 80.0, 71.0])]
                .iter()
                .map(|(name, v)| BarSeries {
                    name: name.to_string(),
                    values: v.iter().map(|&x| Some(x)).collect(),
                    whiskers: v
                        .iter()
                        .map(|&x| Some(Whisker { low: x - 6.0, high: (x + 4.0).min(100.0) }))
                        .collect(),
                })
                .collect();
        BarChart {
            title: "Success rate, 20 x 20 m".into(),
            y_label: "success (%)".into(),
            groups: levels.iter().map(|s| s.to_string()).collect(),
            series,
        }
    }

    #[test]
    fn writes_png_and_svg_with_legend_and_groups() {
        let cfg = BarConfig { width: 700, height: 420, y_max: Some(100.0), ..Default::default() };
        let files = write_bars(&success_chart(), &cfg, &tmp("success")).unwrap();
        assert_eq!(png_size(&files.png), (700, 420));
        assert!(std::fs::metadata(&files.png).unwrap().len() > 3_000);
        let svg = std::fs::read_to_string(&files.svg).unwrap();
        for name in ["PPO-WithMap-WithSshape", "MPC", "moderate", "success (%)"] {
            assert!(svg.contains(name), "{name} missing from the SVG");
        }
    }

    #[test]
    fn energy_chart_single_group_without_some_values() {
        // Energy per method, one group, std whiskers; one method without data.
        let chart = BarChart {
            title: "Energy".into(),
            y_label: "energy (J)".into(),
            groups: vec!["20 x 20 high".into()],
            series: vec![
                BarSeries {
                    name: "A = 0".into(),
                    values: vec![Some(397.53)],
                    whiskers: vec![Some(Whisker::symmetric(397.53, 39.06))],
                },
                BarSeries { name: "A = 0.5".into(), values: vec![None], whiskers: vec![] },
            ],
        };
        let files = write_bars(&chart, &BarConfig::default(), &tmp("energy")).unwrap();
        assert_eq!(png_size(&files.png), (900, 550));
        assert!(std::fs::read_to_string(&files.svg).unwrap().contains("A = 0.5"));
        assert_eq!(y_range(&chart, &BarConfig::default()), (0.0, (397.53 + 39.06) * 1.1));
    }

    #[test]
    fn invalid_input_names_the_field() {
        let cfg = BarConfig::default();
        let stem = tmp("bad");
        let field = |r: Result<FigureFiles, VizError>| match r {
            Err(VizError::Input { field, .. }) => field,
            other => panic!("expected an input error, got {other:?}"),
        };
        let mut c = success_chart();
        c.series.clear();
        assert_eq!(field(write_bars(&c, &cfg, &stem)), "series");
        let mut c = success_chart();
        c.groups.clear();
        assert_eq!(field(write_bars(&c, &cfg, &stem)), "groups");
        let mut c = success_chart();
        c.series[1].values[2] = Some(f64::NAN);
        assert_eq!(field(write_bars(&c, &cfg, &stem)), "series[1].values[2]");
        let mut c = success_chart();
        c.series[0].values.pop();
        assert_eq!(field(write_bars(&c, &cfg, &stem)), "series[0].values");
        let mut c = success_chart();
        c.series[0].whiskers[1] = Some(Whisker { low: 5.0, high: 1.0 });
        assert_eq!(field(write_bars(&c, &cfg, &stem)), "series[0].whiskers[1]");
        let bad = BarConfig { y_min: Some(10.0), y_max: Some(5.0), ..Default::default() };
        assert_eq!(field(write_bars(&success_chart(), &bad, &stem)), "config.y_max");
        let bad = BarConfig { y_max: Some(f64::NAN), ..Default::default() };
        assert_eq!(field(write_bars(&success_chart(), &bad, &stem)), "config.y_max");
        assert!(!stem.with_extension("png").exists());
    }
}
