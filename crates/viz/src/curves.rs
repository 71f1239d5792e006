//! Training curves: a grid of line panels (e.g. losses, episode return, evaluation)
//! from plain data, written as PNG and SVG. Step counts are labelled `500k`, `1M`,
//! `1.5M`; the panels keep a right margin so the last label is not clipped.

use std::path::Path;

use plotters::prelude::*;

use crate::figure::{self, Area, Figure};
use crate::{DrawError, FigureFiles, VizError};

/// One line: `(x, y)` points; non-finite points are skipped.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// One panel with its own y axis.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Panel {
    /// Panel title (e.g. `train/value_loss`).
    pub title: String,
    /// Y-axis label.
    pub y_label: String,
    /// Lines drawn in this panel.
    pub series: Vec<Series>,
}

/// A figure of panels laid out in two columns, sharing the x quantity.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CurvesFigure {
    /// Figure caption.
    pub title: String,
    /// X-axis label (e.g. `environment steps`).
    pub x_label: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
}

const PALETTE: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
];

/// A tick label: `1.5M`, `500k`, `12`, `0.25` (at most 3 significant digits, no
/// trailing zeros).
pub fn tick_label(v: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    let a = v.abs();
    if a >= 1e6 {
        format!("{}M", trim(format!("{:.2}", v / 1e6)))
    } else if a >= 1e3 {
        format!("{}k", trim(format!("{:.1}", v / 1e3)))
    } else if a == 0.0 || a >= 100.0 {
        format!("{v:.0}")
    } else {
        let digits = (2 - a.log10().floor() as i32).clamp(0, 6) as usize;
        trim(format!("{v:.digits$}"))
    }
}

impl Figure for CurvesFigure {
    fn validate(&self) -> Result<(), VizError> {
        if self.panels.is_empty() {
            return Err(VizError::input("panels", "no panels to draw"));
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        (1200, 60 + 300 * self.panels.len().div_ceil(2) as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        draw_on(root, self)
    }
}

/// Writes `<stem>.png` and `<stem>.svg`, 1200 px wide, two panels per row.
pub fn write_curves(fig: &CurvesFigure, stem: &Path) -> Result<FigureFiles, VizError> {
    figure::write(fig, stem)
}

/// The finite points' box, widened where it is flat; `None` without finite points.
fn data_range(panel: &Panel) -> Option<(f64, f64, f64, f64)> {
    let pts =
        panel.series.iter().flat_map(|s| s.points.iter()).filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        return None;
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        let d = y0.abs().max(1e-9) * 0.05;
        (y0, y1) = (y0 - d, y1 + d);
    }
    Some((x0, x1, y0, y1))
}

fn draw_on<DB: DrawingBackend>(root: &Area<DB>, fig: &CurvesFigure) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let root = root.titled(&fig.title, ("sans-serif", 24)).map_err(DrawError::of)?;
    let rows = fig.panels.len().div_ceil(2);
    let areas = root.split_evenly((rows, 2));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        let Some((x0, x1, y0, y1)) = data_range(panel) else {
            // Nothing to draw: leave the panel with its title only.
            area.titled(&format!("{} (no data)", panel.title), ("sans-serif", 16)).map_err(DrawError::of)?;
            continue;
        };
        let pad = (y1 - y0) * 0.05;
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(10)
            .margin_right(30)
            .x_label_area_size(38)
            .y_label_area_size(62)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(DrawError::of)?;
        chart
            .configure_mesh()
            .x_desc(&fig.x_label)
            .y_desc(&panel.y_label)
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(DrawError::of)?;
        for (k, s) in panel.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let line: Vec<(f64, f64)> =
                s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
            let drawn = chart
                .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
                .map_err(DrawError::of)?;
            if !s.label.is_empty() {
                drawn
                    .label(&s.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
            }
            if line.len() < 30 {
                chart
                    .draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(DrawError::of)?;
            }
        }
        if panel.series.iter().any(|s| !s.label.is_empty()) && panel.series.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(DrawError::of)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_png_and_svg() {
        let fig = CurvesFigure {
            title: "test".into(),
            x_label: "steps".into(),
            panels: vec![
                Panel {
                    title: "loss".into(),
                    y_label: "value".into(),
                    series: vec![Series {
                        label: "a".into(),
                        points: (0..50).map(|i| (i as f64, (i as f64).sin())).collect(),
                    }],
                },
                Panel {
                    title: "eval".into(),
                    y_label: "return".into(),
                    series: vec![Series {
                        label: String::new(),
                        points: vec![(0.0, f64::NAN), (1.0, 2.0), (2.0, 3.0)],
                    }],
                },
                Panel { title: "empty".into(), y_label: String::new(), series: vec![] },
            ],
        };
        let dir = std::env::temp_dir().join(format!("trinav-viz-curves-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = write_curves(&fig, &dir.join("c")).unwrap();
        for p in [files.png, files.svg] {
            assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        }
        assert!(write_curves(&CurvesFigure::default(), &dir.join("x")).is_err());
    }

    /// Regression: step ticks printed as "1000000.0" and ran off the panel's edge.
    #[test]
    fn tick_labels_are_short() {
        for (v, s) in
            [(1e6, "1M"), (1.5e6, "1.5M"), (5e5, "500k"), (2.5e3, "2.5k"), (0.0, "0"), (120.0, "120")]
        {
            assert_eq!(tick_label(v), s);
        }
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(-0.0123), "-0.0123");
        assert_eq!(tick_label(12.0), "12");
    }
}
