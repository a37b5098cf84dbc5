//! Figures of the simulator, written with `plotters`: the paper-style page
//! of one run (`figures.png` / `figures.svg`), the side-by-side comparison of
//! the laws (`comparison.png`), the Monte Carlo outcome map (`map.png`),
//! and for a hull its sway and thrust (`hull.png`) and the sideslip
//! ablation (`sideslip.png`).
//!
//! Part of the report layer, outside the pure core. Text in the
//! PNG files is rendered with DejaVu Sans, embedded in the binary through
//! the `dejavu` crate and registered with plotters' `ab_glyph` font table,
//! so no system font (and no fontconfig) is needed. SVG files name the
//! `sans-serif` family and leave the glyphs to the viewer.

mod comparison;
mod figures;
mod hull;
mod map;
mod style;

use std::path::Path;
use std::sync::OnceLock;

use plotters::style::FontStyle;
use thiserror::Error;

pub use comparison::write_comparison_png;
pub use figures::{figure_notes, write_figures, FigureData, FigureRecorder};
pub use hull::{write_hull_png, write_sideslip_png, HullData, HullRecorder, HULL_SIZE};
pub use map::write_map_png;

/// Pixel size of `figures.png` / `figures.svg` (width, height).
pub const FIGURE_SIZE: (u32, u32) = (1800, 2160);
/// Pixel size of `comparison.png`.
pub const COMPARISON_SIZE: (u32, u32) = (1800, 1000);
/// Pixel size of `map.png`.
pub const MAP_SIZE: (u32, u32) = (1400, 900);
/// Most points kept per series of the figure page.
pub const FIGURE_POINTS: usize = 2000;

/// The font family every text of the figures uses.
pub(crate) const FONT: &str = "sans-serif";

/// Failures drawing or writing a figure.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The embedded font could not be registered with plotters.
    #[error("cannot register the embedded font: {0}")]
    Font(String),
    /// Drawing or writing the file failed.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file being written.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// There is nothing to plot.
    #[error("nothing to plot: {0}")]
    Empty(&'static str),
}

/// Registers DejaVu Sans (regular and bold) as `sans-serif`, once.
///
/// # Errors
/// The embedded font is not a valid font file (cannot happen with the
/// shipped bytes; reported rather than panicking).
pub fn register_fonts() -> Result<(), PlotError> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        for (style, bytes) in [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
        ] {
            plotters::style::register_font(FONT, style, bytes)
                .map_err(|_| format!("DejaVu Sans ({}) is not a valid font", style.as_str()))?;
        }
        Ok(())
    })
    .clone()
    .map_err(PlotError::Font)
}

pub(crate) type Drawn = Result<(), String>;

/// Turns any displayable error into the message of [`PlotError::Draw`].
pub(crate) trait OrMessage<T> {
    fn msg(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> OrMessage<T> for Result<T, E> {
    fn msg(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

pub(crate) fn draw_err(path: &Path) -> impl FnOnce(String) -> PlotError + '_ {
    move |message| PlotError::Draw {
        path: path.display().to_string(),
        message,
    }
}
