//! The one writer: every figure is drawn once per backend, as `<stem>.png` and
//! `<stem>.svg`, each to a temporary sibling renamed into place, so a reader never sees
//! half a figure and an error names the file.

use crate::{DrawError, VizError};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The files one figure was written to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureFiles {
    /// The PNG file.
    pub png: PathBuf,
    /// The SVG file.
    pub svg: PathBuf,
}

/// A drawing area of any backend.
pub type Area<DB> = DrawingArea<DB, Shift>;

/// Something that draws itself on a blank area of its size.
pub trait Figure {
    /// Checks the input; the error names the first offending field.
    fn validate(&self) -> Result<(), VizError>;
    /// Image size in pixels (width, height).
    fn size(&self) -> (u32, u32);
    /// Draws on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static;
}

/// Validates `fig` and writes `<stem>.png` and `<stem>.svg` (the parent directory must
/// exist). Nothing is written when the input is invalid.
pub fn write<F: Figure>(fig: &F, stem: &Path) -> Result<FigureFiles, VizError> {
    fig.validate()?;
    crate::fonts::ensure();
    let files = FigureFiles { png: stem.with_extension("png"), svg: stem.with_extension("svg") };
    let size = fig.size();
    render(&files.png, |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        paint(fig, &root)
    })?;
    render(&files.svg, |tmp| {
        let root = SVGBackend::new(tmp, size).into_drawing_area();
        paint(fig, &root)
    })?;
    Ok(files)
}

fn paint<F: Figure, DB: DrawingBackend>(fig: &F, root: &Area<DB>) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(DrawError::of)?;
    fig.draw(root)?;
    root.present().map_err(DrawError::of)
}

fn render(path: &Path, draw: impl FnOnce(&Path) -> Result<(), DrawError>) -> Result<(), VizError> {
    let name = path.file_name().and_then(|s| s.to_str()).unwrap_or("figure");
    // The backend picks the encoder from the extension, so the temporary name keeps it.
    let tmp = path.with_file_name(format!(".tmp-{}-{name}", std::process::id()));
    let fail = |message: String| {
        let _ = std::fs::remove_file(&tmp);
        VizError::Draw { path: path.to_path_buf(), message }
    };
    draw(&tmp).map_err(|e| fail(e.0))?;
    std::fs::rename(&tmp, path).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Blank;
    impl Figure for Blank {
        fn validate(&self) -> Result<(), VizError> {
            Ok(())
        }
        fn size(&self) -> (u32, u32) {
            (50, 40)
        }
        fn draw<DB: DrawingBackend>(&self, _: &Area<DB>) -> Result<(), DrawError> {
            Ok(())
        }
    }

    /// Regression: a figure that could not be written said only "drawing failed".
    #[test]
    fn a_write_error_names_the_file() {
        let stem = Path::new("/nonexistent-dir/fig");
        let e = write(&Blank, stem).unwrap_err();
        assert!(e.to_string().contains("/nonexistent-dir/fig.png"), "{e}");
    }
}
