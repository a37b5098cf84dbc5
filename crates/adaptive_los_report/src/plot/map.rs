//! `map.png`: the Monte Carlo runs over (current direction relative to the
//! path, Uc / Ut), with the theory's limit curves.

use std::path::Path;

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::extent::{audited, within, Drawing};
use super::style::*;
use super::{draw_err, register_fonts, Drawn, OrMessage, PlotError, FONT, MAP_SIZE};
use adaptive_los_studies::montecarlo::{FailureCause, McRun, McSummary};

/// Viridis-like colour for `x` in [0, 1].
fn ramp(x: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.25, (59.0, 82.0, 139.0)),
        (0.5, (33.0, 145.0, 140.0)),
        (0.75, (94.0, 201.0, 98.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let x = x.clamp(0.0, 1.0);
    let i = STOPS
        .iter()
        .rposition(|(s, _)| *s <= x)
        .unwrap_or(0)
        .min(STOPS.len() - 2);
    let (s0, c0) = STOPS[i];
    let (s1, c1) = STOPS[i + 1];
    let f = (x - s0) / (s1 - s0);
    let mix = |a: f64, b: f64| (a + (b - a) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

/// The limit |theta_y| = M_theta (the projection's bound).
const BOUND_STROKE: Stroke = Stroke {
    color: RED_,
    width: 2,
    dash: Some((10, 6)),
};
/// The limit |theta_y| = Ut - theta_x (alpha_y saturates).
const SATURATION_STROKE: Stroke = Stroke {
    color: BLACK_,
    width: 2,
    dash: Some((3, 5)),
};

fn draw_map<DB: DrawingBackend<ErrorType: 'static>>(
    root: &DrawingArea<DB, Shift>,
    runs: &[McRun],
    summary: &McSummary,
    title: &str,
) -> Drawn {
    root.fill(&WHITE).msg()?;
    let (w, _) = root.dim_in_pixel();
    let (plot, key) = root.split_horizontally(w - 190);
    let ut = summary.virtual_speed_m_s;
    let frac_max = runs
        .iter()
        .map(|r| r.input.current_speed_m_s / ut)
        .fold(0.0_f64, f64::max)
        .max(0.05);
    let t_max = runs
        .iter()
        .filter_map(|r| r.outcome.convergence_time_s)
        .fold(1.0_f64, f64::max);
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, (FONT, 22).into_font().style(FontStyle::Bold))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(-180.0..180.0, 0.0..frac_max * 1.04)
        .msg()?;
    chart
        .configure_mesh()
        .x_desc("current direction relative to the path, βc - γp (deg)")
        .y_desc("current speed Uc / Ut")
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .x_labels(13)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .msg()?;
    // Where the theory stops holding, for the default design constants.
    // A point above the chart is a gap (NaN), so a curve that leaves the
    // chart and comes back is not joined across.
    let y_top = frac_max * 1.04;
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (-1800..=1800)
            .map(|k| f64::from(k) / 10.0)
            .map(|deg| {
                let y = f(deg.to_radians());
                (deg, if y > 0.0 && y <= y_top { y } else { f64::NAN })
            })
            .collect()
    };
    let m_theta = summary.theta_y_bound_m_s;
    let proj = curve(&|r| m_theta / (r.sin().abs() * ut));
    draw_line(&mut chart, None, proj, BOUND_STROKE)?;
    let sat = curve(&|r| 1.0 / (r.sin().abs() + r.cos()));
    draw_line(&mut chart, None, sat, SATURATION_STROKE)?;
    let at: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| {
            (
                r.input.direction_rel_path_deg,
                r.input.current_speed_m_s / ut,
            )
        })
        .collect();
    within(&chart, "runs", at);
    for r in runs {
        let x = r.input.direction_rel_path_deg;
        let y = r.input.current_speed_m_s / ut;
        match (r.outcome.failure(), r.outcome.convergence_time_s) {
            (None, Some(t)) => {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (x, y),
                        4,
                        ramp(t / t_max).filled(),
                    )))
                    .msg()?;
            }
            (cause, _) => {
                let cause = cause.unwrap_or(FailureCause::NotSettled);
                draw_mark(chart.plotting_area(), cause, (x, y))?;
            }
        }
    }
    // Key: colour ramp of convergence time and the marks.
    let (kw, kh) = key.dim_in_pixel();
    let (x0, y0, bar_h) = (20i32, 80i32, (kh as i32 - 410).max(100));
    key.draw(&Text::new("converged", (8, 30), (FONT, 15).into_font()))
        .msg()?;
    key.draw(&Text::new("after (s):", (8, 50), (FONT, 15).into_font()))
        .msg()?;
    for i in 0..bar_h {
        let f = 1.0 - f64::from(i) / f64::from(bar_h);
        key.draw(&Rectangle::new(
            [(x0, y0 + i), (x0 + 24, y0 + i + 1)],
            ramp(f).filled(),
        ))
        .msg()?;
    }
    for (f, label) in [(1.0, t_max), (0.5, 0.5 * t_max), (0.0, 0.0)] {
        let y = y0 + ((1.0 - f) * f64::from(bar_h)) as i32;
        key.draw(&Text::new(
            format!("{label:.0}"),
            (x0 + 30, y - 7),
            (FONT, 14).into_font(),
        ))
        .msg()?;
    }
    let mut y = y0 + bar_h + 30;
    key.draw(&Text::new("failed:", (8, y - 8), (FONT, 15).into_font()))
        .msg()?;
    for cause in FailureCause::ALL {
        let label = match cause {
            FailureCause::ThetaYHatAtBound => "θy est. at Mθ",
            FailureCause::AlphaYSaturated => "αy saturated",
            FailureCause::HullSlow => "hull slower than u_rd",
            FailureCause::HeadingLag => "heading lags ψd",
            FailureCause::LowRelativeSpeed => "Ur < Ut/2 at the end",
            FailureCause::NotSettled => "not settled",
            FailureCause::Error => "input error",
        };
        y += 24;
        draw_mark(&key, cause, (x0 + 8, y))?;
        key.draw(&Text::new(label, (x0 + 22, y - 8), (FONT, 14).into_font()))
            .msg()?;
    }
    y += 40;
    key.draw(&legend_mark(BOUND_STROKE, (x0 - 6, y))).msg()?;
    for (i, line) in ["|θy| = Mθ", format!("(Mθ = {m_theta} m/s)").as_str()]
        .iter()
        .enumerate()
    {
        key.draw(&Text::new(
            line.to_string(),
            (x0 + 22, y - 8 + 18 * i as i32),
            (FONT, 14).into_font(),
        ))
        .msg()?;
    }
    y += 50;
    key.draw(&legend_mark(SATURATION_STROKE, (x0 - 6, y)))
        .msg()?;
    for (i, line) in ["|θy| = Ut - θx", "(αy saturates)"].iter().enumerate() {
        key.draw(&Text::new(
            line.to_string(),
            (x0 + 22, y - 8 + 18 * i as i32),
            (FONT, 14).into_font(),
        ))
        .msg()?;
    }
    let _ = kw;
    Ok(())
}

/// Draws the marker of a failed run at `at` (data coordinates on the chart,
/// pixels on the key).
fn draw_mark<DB: DrawingBackend<ErrorType: 'static>, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    cause: FailureCause,
    at: CT::From,
) -> Drawn {
    let mark = EmptyElement::at(at);
    match cause {
        FailureCause::ThetaYHatAtBound => area
            .draw(&(mark + Cross::new((0, 0), 5, line_style(RED_, 2))))
            .msg(),
        FailureCause::AlphaYSaturated => area
            .draw(&(mark + Cross::new((0, 0), 5, line_style(BLACK, 2))))
            .msg(),
        FailureCause::HullSlow => area
            .draw(&(mark + TriangleMarker::new((0, 0), 6, BLUE_.filled())))
            .msg(),
        FailureCause::HeadingLag => area
            .draw(&(mark + Circle::new((0, 0), 5, line_style(BLUE_, 2))))
            .msg(),
        FailureCause::LowRelativeSpeed => area
            .draw(&(mark + TriangleMarker::new((0, 0), 6, PURPLE_.filled())))
            .msg(),
        FailureCause::NotSettled => area
            .draw(&(mark + TriangleMarker::new((0, 0), 6, ORANGE_.filled())))
            .msg(),
        FailureCause::Error => area
            .draw(&(mark + Rectangle::new([(-4, -4), (4, 4)], GREY_.filled())))
            .msg(),
    }
}

/// Writes `map.png`: each Monte Carlo run at (current direction relative to
/// the path, current speed / Ut), coloured by convergence time, failures
/// crossed, with the theoretical limits |theta_y| = M_theta and
/// |theta_y| = Ut - theta_x drawn.
///
/// # Errors
/// Font registration, drawing or writing fails; or `runs` is empty.
pub fn write_map_png(
    path: &Path,
    runs: &[McRun],
    summary: &McSummary,
) -> Result<Drawing, PlotError> {
    let title = format!(
        "Monte Carlo: {} runs of `{}`, {:.1} % converged",
        summary.runs,
        summary.law,
        100.0 * summary.convergence_rate
    );
    write_map_png_titled(path, runs, summary, &title)
}

/// [`write_map_png`] under another title (`tune` names the hull and the
/// proposal).
///
/// # Errors
/// As [`write_map_png`].
pub fn write_map_png_titled(
    path: &Path,
    runs: &[McRun],
    summary: &McSummary,
    title: &str,
) -> Result<Drawing, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::Empty("no Monte Carlo run"));
    }
    register_fonts()?;
    let root = BitMapBackend::new(path, MAP_SIZE).into_drawing_area();
    let (drawn, drawing) = audited(|| draw_map(&root, runs, summary, title));
    drawn.map_err(draw_err(path))?;
    root.present().msg().map_err(draw_err(path))?;
    Ok(drawing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_are_viridis() {
        assert_eq!(ramp(0.0), RGBColor(68, 1, 84));
        assert_eq!(ramp(1.0), RGBColor(253, 231, 37));
    }
}
