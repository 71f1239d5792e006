//! Legends drawn as rows of (mark, label) in their own strip outside the plot, so a
//! legend never covers data.

use crate::figure::Area;
use crate::DrawError;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// How an entry is marked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A short line (a trajectory, a movement range).
    Line(RGBColor),
    /// A filled square (an obstacle, a bar).
    Box(RGBColor),
    /// A cross (the start).
    Cross(RGBColor),
    /// A filled dot (a target).
    Dot(RGBColor),
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendItem {
    /// Text.
    pub label: String,
    /// Mark before the text.
    pub mark: Mark,
}

impl LegendItem {
    /// An entry.
    pub fn new(label: impl Into<String>, mark: Mark) -> Self {
        LegendItem { label: label.into(), mark }
    }
}

const ROW: i32 = 20;
const LEFT: i32 = 12;

fn font<'a>(px: u32) -> TextStyle<'a> {
    ("sans-serif", px).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center))
}

/// Rough text width (DejaVu Sans averages about 0.6 em per character).
fn text_width(label: &str, px: u32) -> i32 {
    (label.chars().count() as f64 * 0.6 * px as f64).ceil() as i32
}

/// Top-left corners of the entries laid out in rows within `width` pixels.
fn layout(items: &[LegendItem], width: u32, px: u32) -> Vec<(i32, i32)> {
    let (mut x, mut row) = (LEFT, 0);
    items
        .iter()
        .map(|it| {
            let w = 18 + 6 + text_width(&it.label, px) + 16;
            if x + w > width as i32 - 4 && x > LEFT {
                x = LEFT;
                row += 1;
            }
            let at = (x, row * ROW);
            x += w;
            at
        })
        .collect()
}

/// Height in pixels of the strip the legend needs at `width` (0 without entries).
pub fn height(items: &[LegendItem], width: u32, px: u32) -> u32 {
    layout(items, width, px).last().map_or(0, |&(_, y)| (y + ROW + 6) as u32)
}

/// Draws the entries in rows on `area` (use a strip of [`height`] pixels).
pub fn draw<DB: DrawingBackend>(area: &Area<DB>, items: &[LegendItem], px: u32) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    for (it, (x, y)) in items.iter().zip(layout(items, w, px)) {
        let yc = y + ROW / 2 + 3;
        match it.mark {
            Mark::Line(c) => area.draw(&PathElement::new(vec![(x, yc), (x + 18, yc)], c.stroke_width(3))),
            Mark::Box(c) => area.draw(&Rectangle::new([(x + 2, yc - 7), (x + 16, yc + 7)], c.filled())),
            Mark::Cross(c) => area.draw(&Cross::new((x + 9, yc), 6, c.stroke_width(3))),
            Mark::Dot(c) => area.draw(&Circle::new((x + 9, yc), 6, c.filled())),
        }
        .map_err(DrawError::of)?;
        area.draw(&Text::new(it.label.clone(), (x + 24, yc), font(px))).map_err(DrawError::of)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_wrap_into_rows_that_fit() {
        let items: Vec<_> =
            (0..6).map(|i| LegendItem::new(format!("method {i}"), Mark::Line(BLACK))).collect();
        let one_row = height(&items, 2000, 13);
        let narrow = height(&items, 300, 13);
        assert_eq!(one_row, (ROW + 6) as u32);
        assert!(narrow > one_row);
        for (x, _) in layout(&items, 300, 13) {
            assert!(x < 300);
        }
        assert_eq!(height(&[], 300, 13), 0);
    }
}
