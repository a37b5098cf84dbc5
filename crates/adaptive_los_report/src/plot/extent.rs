//! What a figure could not show. plotters clips a series to its panel's
//! axes without a word, so a range chosen too small hides data (the
//! trajectory of `hull.png` once stopped at 155 m East of the 330 m the
//! vessel made). Every series goes through [`within`] on its way to a
//! chart; the `write_*` functions collect what fell outside and return it
//! in a [`Drawing`], which the tests require empty and the binary reports.

use std::cell::RefCell;
use std::fmt;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::{Cartesian2d, ChartContext, DrawingBackend};

/// A series with points outside its panel's axes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Clipped {
    /// The series' label in its legend.
    pub series: String,
    /// Finite points outside the axes.
    pub outside: usize,
    /// Finite points of the series.
    pub of: usize,
}

impl fmt::Display for Clipped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} of {} points outside the axes",
            self.series, self.outside, self.of
        )
    }
}

/// What a written figure showed: the series it clipped, if any.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
#[must_use = "a figure that clipped data should say so"]
pub struct Drawing {
    /// Series with points outside their axes (empty: everything shown).
    pub clipped: Vec<Clipped>,
}

impl Drawing {
    /// True when every finite point of every series lies within its axes.
    pub fn shows_everything(&self) -> bool {
        self.clipped.is_empty()
    }
}

thread_local! {
    /// The figure being drawn on this thread (drawing is synchronous).
    static CLIPPED: RefCell<Option<Vec<Clipped>>> = const { RefCell::new(None) };
}

/// Runs `draw` and collects what its series left outside their axes.
pub(super) fn audited<T>(draw: impl FnOnce() -> T) -> (T, Drawing) {
    let outer = CLIPPED.with(|c| c.replace(Some(Vec::new())));
    let out = draw();
    let clipped = CLIPPED.with(|c| c.replace(outer)).unwrap_or_default();
    (out, Drawing { clipped })
}

/// Passes `pts` through, noting how many lie outside `chart`'s axes.
/// Non-finite points are gaps, not data, and are not counted.
pub(super) fn within<'a, DB: DrawingBackend + 'a>(
    chart: &ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    series: &str,
    pts: Vec<(f64, f64)>,
) -> Vec<(f64, f64)> {
    let (x, y) = (chart.x_range(), chart.y_range());
    // A hair of slack: a range computed from the data ends on it exactly.
    let slack = |r: &std::ops::Range<f64>| 1e-9 * (r.end - r.start).abs().max(1.0);
    let (sx, sy) = (slack(&x), slack(&y));
    let finite = pts.iter().filter(|(a, b)| a.is_finite() && b.is_finite());
    let (mut of, mut outside) = (0, 0);
    for &(a, b) in finite {
        of += 1;
        let inside = a >= x.start - sx && a <= x.end + sx && b >= y.start - sy && b <= y.end + sy;
        outside += usize::from(!inside);
    }
    if outside > 0 {
        CLIPPED.with(|c| {
            if let Some(v) = c.borrow_mut().as_mut() {
                v.push(Clipped {
                    series: series.to_string(),
                    outside,
                    of,
                });
            }
        });
    }
    pts
}

#[cfg(test)]
mod tests {
    use plotters::prelude::*;

    use super::*;
    use crate::plot::style::{draw_line, Stroke, BLUE_};

    /// A series drawn past its axes is reported, with its counts; NaN gaps
    /// are not counted; nothing is reported outside an audit.
    #[test]
    fn points_past_the_axes_are_reported() {
        let (w, h) = (120u32, 80u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let (drawn, drawing) = audited(|| {
            let mut chart = ChartBuilder::on(&root)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .unwrap();
            let pts = vec![
                (0.5, 0.5),
                (f64::NAN, 0.2),
                (2.0, 0.5),
                (0.5, -1.0),
                (1.0, 1.0),
            ];
            draw_line(&mut chart, Some("x"), pts, Stroke::solid(BLUE_, 1))
        });
        drawn.unwrap();
        assert_eq!(
            drawing.clipped,
            [Clipped {
                series: "x".into(),
                outside: 2,
                of: 4
            }]
        );
        assert_eq!(
            drawing.clipped[0].to_string(),
            "x: 2 of 4 points outside the axes"
        );
        let mut chart = ChartBuilder::on(&root)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .unwrap();
        let pts = within(&chart, "y", vec![(5.0, 5.0)]);
        draw_line(&mut chart, None, pts, Stroke::solid(BLUE_, 1)).unwrap();
        let ((), empty) = audited(|| ());
        assert!(empty.shows_everything());
    }
}
