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
mod extent;
mod figures;
mod hull;
mod map;
mod style;

use std::path::Path;
use std::sync::OnceLock;

use plotters::style::FontStyle;
use thiserror::Error;

pub use comparison::write_comparison_png;
pub use extent::{Clipped, Drawing};
pub use figures::{figure_notes, write_figures, DataSource, FigureData, FigureRecorder};
pub use hull::{write_hull_png, write_sideslip_png, HullData, HullRecorder, HULL_SIZE};
pub use map::{write_map_png, write_map_png_titled};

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
    /// The embedded font (this style of DejaVu Sans) could not be
    /// registered with plotters.
    #[error("cannot register the embedded font: DejaVu Sans ({0}) is not a valid font")]
    Font(&'static str),
    /// Drawing or writing the file failed.
    #[error("cannot draw {path}: {source}")]
    Draw {
        /// The file being written.
        path: String,
        /// plotters' error (its type depends on the backend, PNG or SVG).
        #[source]
        source: DrawFailure,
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
    // The outcome is kept (plotters' font table is global): the style
    // that failed, which is all its error says.
    static DONE: OnceLock<Result<(), &'static str>> = OnceLock::new();
    DONE.get_or_init(|| {
        for (style, name, bytes) in [
            (FontStyle::Normal, "normal", dejavu::sans::regular()),
            (FontStyle::Bold, "bold", dejavu::sans::bold()),
        ] {
            plotters::style::register_font(FONT, style, bytes).map_err(|_| name)?;
        }
        Ok(())
    })
    .map_err(PlotError::Font)
}

/// plotters' error, whichever backend raised it.
pub type DrawFailure = Box<dyn std::error::Error + Send + Sync>;

pub(crate) type Drawn = Result<(), DrawFailure>;

/// Boxes plotters' backend-specific error, keeping it as the source of
/// [`PlotError::Draw`].
pub(crate) trait OrMessage<T> {
    fn msg(self) -> Result<T, DrawFailure>;
}

impl<T, E: std::error::Error + Send + Sync + 'static> OrMessage<T> for Result<T, E> {
    fn msg(self) -> Result<T, DrawFailure> {
        self.map_err(|e| Box::new(e) as DrawFailure)
    }
}

pub(crate) fn draw_err(path: &Path) -> impl FnOnce(DrawFailure) -> PlotError + '_ {
    move |source| PlotError::Draw {
        path: path.display().to_string(),
        source,
    }
}
