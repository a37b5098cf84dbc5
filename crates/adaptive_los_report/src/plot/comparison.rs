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
    let wp_e: Vec<f64> = waypoints_ne.iter().map(|w| w[1]).collect();
    let wp_n: Vec<f64> = waypoints_ne.iter().map(|w| w[0]).collect();
    let mut es: Vec<&[f64]> = runs.iter().map(|r| r.trace.east_m.as_slice()).collect();
    let mut ns: Vec<&[f64]> = runs.iter().map(|r| r.trace.north_m.as_slice()).collect();
    es.push(&wp_e);
    ns.push(&wp_n);
    let mut chart = ne_chart(&right, "Trajectories", range_of(&es), range_of(&ns))?;
    // The path extended as far as the farthest vessel got.
    let far = runs
        .iter()
        .filter_map(|r| r.trace.north_m.last().zip(r.trace.east_m.last()))
        .map(|(n, e)| (*n, *e))
        .max_by(|a, b| {
            let d = |p: &(f64, f64)| p.0.hypot(p.1);
            d(a).total_cmp(&d(b))
        });
    draw_line(
        &mut chart,
        Some("path"),
        path_points(waypoints_ne, far),
        Stroke::solid(BLACK_, 3),
    )?;
    for r in runs {
        let pts: Vec<(f64, f64)> = r
            .trace
            .east_m
            .iter()
            .zip(&r.trace.north_m)
            .map(|(e, n)| (*e, *n))
            .collect();
        draw_line(
            &mut chart,
            Some(r.stats.law.name()),
            pts,
            law_stroke(r.stats.law),
        )?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 0.9, 16)?;
    Ok(())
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
