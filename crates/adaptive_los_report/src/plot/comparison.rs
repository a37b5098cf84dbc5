//! `comparison.png`: every law's errors over time and trajectories.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::extent::{audited, Drawing};
use super::style::*;
use super::{draw_err, register_fonts, Drawn, OrMessage, PlotError, COMPARISON_SIZE, FONT};
use adaptive_los_offline::Scenario;
use adaptive_los_studies::compare::LawRun;

fn draw_comparison<DB: DrawingBackend<ErrorType: 'static>>(
    root: &DrawingArea<DB, Shift>,
    runs: &[LawRun],
    waypoints_ne: &[[f64; 2]],
    title: &str,
) -> Drawn {
    root.fill(&WHITE).msg()?;
    let (w, h) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(48);
    let title_style: TextStyle<'_> = (FONT, 26).into_font().style(FontStyle::Bold).into();
    let (tw, _) = head.estimate_text_size(title, &title_style).msg()?;
    head.draw(&Text::new(
        title.to_string(),
        ((w.saturating_sub(tw) / 2) as i32, 12),
        title_style,
    ))
    .msg()?;
    let (top, right) = body.split_vertically((h - 48) / 2);
    let (ye_area, xe_area) = top.split_horizontally(w / 2);
    for (area, name, unit, pick) in [
        (&ye_area, "Cross-track error ye", "m", 0usize),
        (&xe_area, "Along-track error xe", "m", 1usize),
    ] {
        let Some(first) = runs.first() else {
            return Err("no runs".into());
        };
        let t = &first.trace.t_s;
        let curves: Vec<Curve<'_>> = runs
            .iter()
            .map(|r| {
                Curve::styled(
                    r.stats.law.name(),
                    if pick == 0 {
                        &r.trace.ye_m
                    } else {
                        &r.trace.xe_m
                    },
                    law_stroke(r.stats.law),
                )
            })
            .collect();
        time_panel(area, name, unit, t, &curves)?;
    }
    let tracks: Vec<(&str, &[f64], &[f64], Stroke)> = runs
        .iter()
        .map(|r| {
            (
                r.stats.law.name(),
                r.trace.north_m.as_slice(),
                r.trace.east_m.as_slice(),
                law_stroke(r.stats.law),
            )
        })
        .collect();
    draw_tracks(&right, "Trajectories", waypoints_ne, &tracks)
}

/// Writes `comparison.png`: ye and xe of every law over time, and their
/// trajectories.
///
/// # Errors
/// Font registration, drawing or writing fails; or `runs` is empty.
pub fn write_comparison_png(
    path: &Path,
    runs: &[LawRun],
    scenario: &Scenario,
    title: &str,
) -> Result<Drawing, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::Empty("no law was run"));
    }
    register_fonts()?;
    let root = BitMapBackend::new(path, COMPARISON_SIZE).into_drawing_area();
    let (drawn, drawing) = audited(|| draw_comparison(&root, runs, &scenario.waypoints_ned, title));
    drawn.map_err(draw_err(path))?;
    root.present().msg().map_err(draw_err(path))?;
    Ok(drawing)
}
