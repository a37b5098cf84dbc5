//! Colours, curves, axes and the two chart kinds (time panel, equal-scale
//! North-East chart) that every figure shares.

use adaptive_los_core::LawKind;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::extent::within;
use super::{DrawFailure, Drawn, OrMessage, FONT};

pub(super) const BLUE_: RGBColor = RGBColor(31, 119, 180);
pub(super) const ORANGE_: RGBColor = RGBColor(255, 127, 14);
pub(super) const GREEN_: RGBColor = RGBColor(44, 160, 44);
pub(super) const RED_: RGBColor = RGBColor(214, 39, 40);
pub(super) const PURPLE_: RGBColor = RGBColor(148, 103, 189);
pub(super) const GREY_: RGBColor = RGBColor(110, 110, 110);
pub(super) const BLACK_: RGBColor = RGBColor(0, 0, 0);

/// Colour of each law in the comparison.
pub(super) fn law_color(k: LawKind) -> RGBColor {
    match k {
        LawKind::Adaptive => BLUE_,
        LawKind::Los => RED_,
        LawKind::Ilos => GREEN_,
        LawKind::Alos => PURPLE_,
    }
}

/// How a line is drawn: colour, width in pixels, and dashes (dash, gap in
/// pixels) or none. Its legend mark is drawn the same way.
#[derive(Debug, Clone, Copy)]
pub(super) struct Stroke {
    pub(super) color: RGBColor,
    pub(super) width: u32,
    pub(super) dash: Option<(u32, u32)>,
}

impl Stroke {
    pub(super) const fn solid(color: RGBColor, width: u32) -> Self {
        Self {
            color,
            width,
            dash: None,
        }
    }

    pub(super) const fn dashed(color: RGBColor, width: u32) -> Self {
        Self {
            color,
            width,
            dash: Some((9, 6)),
        }
    }
}

/// How each law's curves are drawn. ILOS and ALOS make the same xe (neither
/// adapts the along-track speed) and nearly the same track, so ILOS is
/// drawn wide underneath and ALOS dashed on top: both stay visible.
pub(super) fn law_stroke(k: LawKind) -> Stroke {
    match k {
        LawKind::Ilos => Stroke::solid(law_color(k), 5),
        LawKind::Alos => Stroke::dashed(law_color(k), 2),
        LawKind::Adaptive | LawKind::Los => Stroke::solid(law_color(k), 2),
    }
}

/// One curve of a panel.
pub(super) struct Curve<'a> {
    pub(super) label: &'a str,
    pub(super) ys: &'a [f64],
    pub(super) stroke: Stroke,
}

impl<'a> Curve<'a> {
    pub(super) fn solid(label: &'a str, ys: &'a [f64], color: RGBColor) -> Self {
        Self::styled(label, ys, Stroke::solid(color, 2))
    }

    pub(super) fn dashed(label: &'a str, ys: &'a [f64], color: RGBColor) -> Self {
        Self::styled(label, ys, Stroke::dashed(color, 2))
    }

    pub(super) fn styled(label: &'a str, ys: &'a [f64], stroke: Stroke) -> Self {
        Self { label, ys, stroke }
    }

    pub(super) fn drawable(&self) -> bool {
        self.ys.iter().any(|y| y.is_finite())
    }
}

/// Draws the polyline `pts` on `chart` with `stroke` (each finite run of
/// points a line of its own), listed in the legend as `label` when given.
/// The points pass through [`within`], so what the axes cut is reported.
pub(super) fn draw_line<'a, DB: DrawingBackend<ErrorType: 'static> + 'a>(
    chart: &mut Chart<'a, DB>,
    label: Option<&str>,
    pts: Vec<(f64, f64)>,
    stroke: Stroke,
) -> Drawn {
    let pts = within(chart, label.unwrap_or("(unlabelled)"), pts);
    let style = line_style(stroke.color, stroke.width);
    let mut first = true;
    let finite = pts
        .split(|(x, y)| !(x.is_finite() && y.is_finite()))
        .filter(|r| !r.is_empty());
    let runs: Vec<Vec<(f64, f64)>> = finite
        .flat_map(|run| {
            let px: Vec<(i32, i32)> = run.iter().map(|p| chart.backend_coord(p)).collect();
            split_at_sharp_turns(&px)
                .into_iter()
                .map(|(a, b)| run[a..=b].to_vec())
                .collect::<Vec<_>>()
        })
        .collect();
    for run in runs {
        let anno = match stroke.dash {
            Some((dash, gap)) => chart
                .draw_series(DashedLineSeries::new(run, dash, gap, style))
                .msg()?,
            None => chart.draw_series(LineSeries::new(run, style)).msg()?,
        };
        if let (true, Some(label)) = (first, label) {
            anno.label(label).legend(move |at| legend_mark(stroke, at));
        }
        first = false;
    }
    Ok(())
}

/// Index ranges (first, last, inclusive) of a polyline of pixel points,
/// cut where it turns back by more than 120 deg, the cut point in both
/// pieces. plotters joins the segments of a line wider than 1 px at the
/// miter on the inner side of each corner, uncapped: at a near reversal
/// (a heading wrapping from +180 to -180 deg, a sharp spike) the miter
/// reaches far across the panel and into the panels around it.
pub(super) fn split_at_sharp_turns(px: &[(i32, i32)]) -> Vec<(usize, usize)> {
    const COS_120_DEG: f64 = -0.5;
    let mut pieces = Vec::new();
    let mut start = 0;
    // The last segment of non-zero length: its direction and end index.
    let mut last: Option<((f64, f64), usize)> = None;
    for i in 1..px.len() {
        let d = (
            f64::from(px[i].0 - px[i - 1].0),
            f64::from(px[i].1 - px[i - 1].1),
        );
        let len = d.0.hypot(d.1);
        if len == 0.0 {
            continue;
        }
        let d = (d.0 / len, d.1 / len);
        if let Some((prev, corner)) = last {
            if prev.0 * d.0 + prev.1 * d.1 < COS_120_DEG {
                pieces.push((start, corner));
                start = corner;
            }
        }
        last = Some((d, i));
    }
    pieces.push((start, px.len().saturating_sub(1)));
    pieces
}

/// The legend's sample of a line drawn with `stroke`, at `(x, y)` pixels:
/// dashed if the line is. (One element type for both: a solid sample is
/// one dash longer than the sample.)
pub(super) fn legend_mark(
    stroke: Stroke,
    (x, y): (i32, i32),
) -> DashedPathElement<std::vec::IntoIter<(i32, i32)>, u32> {
    const LEN: i32 = 24;
    // Shorter dashes than the curve's, so the sample shows two of them.
    let (dash, gap) = stroke.dash.map_or((2 * LEN as u32, 1), |(d, g)| {
        ((d / 2).max(3), (g / 2).max(2))
    });
    DashedPathElement::new(
        vec![(x, y), (x + LEN, y)],
        dash,
        gap,
        line_style(stroke.color, stroke.width),
    )
}

/// (min, max) of the finite values, padded so that a flat line still gets a
/// visible range.
pub(super) fn padded_range<'a>(values: impl Iterator<Item = &'a f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    let span = hi - lo;
    let pad = if span > 1e-9 * lo.abs().max(hi.abs()).max(1e-12) {
        0.06 * span
    } else {
        0.1 * lo.abs().max(1.0)
    };
    Some((lo - pad, hi + pad))
}

/// Axis tick text: as few decimals as the value needs (at most 3).
pub(super) fn tick(v: &f64) -> String {
    let mut s = format!("{v:.3}");
    while s.contains('.') && (s.ends_with('0') || s.ends_with('.')) {
        s.pop();
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

pub(super) fn line_style(color: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: color.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

/// A chart on f64 axes, as every figure draws.
pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The grid, tick labels and axis titles of a time panel or a North-East
/// chart.
pub(super) fn draw_mesh<'a, DB: DrawingBackend<ErrorType: 'static> + 'a>(
    chart: &mut Chart<'a, DB>,
    x_desc: &str,
    y_desc: &str,
) -> Drawn {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .max_light_lines(2)
        .draw()
        .msg()
}

/// The legend box at `position`, on a white background of opacity
/// `background`, in `font_px` text.
pub(super) fn draw_legend<'a, DB: DrawingBackend<ErrorType: 'static> + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
    background: f64,
    font_px: u32,
) -> Drawn {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(background))
        .border_style(BLACK.mix(0.3))
        .label_font((FONT, font_px))
        .draw()
        .msg()
}

/// What an empty panel of a simulation says: its law has no such value.
pub(super) const NOT_COMPUTED: &str = "not computed by this law";

/// A time-series panel: title, unit, curves over `t`; "not computed by this
/// law" when no curve has a value.
pub(super) fn time_panel<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    unit: &str,
    t: &[f64],
    curves: &[Curve<'_>],
) -> Drawn {
    time_panel_noting(area, title, unit, t, curves, NOT_COMPUTED)
}

/// As [`time_panel`], with `empty_note` written across a panel whose
/// curves have no value.
pub(super) fn time_panel_noting<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    unit: &str,
    t: &[f64],
    curves: &[Curve<'_>],
    empty_note: &str,
) -> Drawn {
    let shown: Vec<&Curve<'_>> = curves.iter().filter(|c| c.drawable()).collect();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last()
            .copied()
            .unwrap_or(1.0)
            .max(t.first().copied().unwrap_or(0.0) + 1e-9),
    );
    let (y0, y1) = padded_range(shown.iter().flat_map(|c| c.ys.iter())).unwrap_or((-1.0, 1.0));
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20).into_font().style(FontStyle::Bold))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(66)
        .build_cartesian_2d(t0..t1, y0..y1)
        .msg()?;
    draw_mesh(&mut chart, "t (s)", unit)?;
    for c in &shown {
        let pts = t.iter().copied().zip(c.ys.iter().copied()).collect();
        draw_line(&mut chart, Some(c.label), pts, c.stroke)?;
    }
    if shown.is_empty() {
        let style = (FONT, 16).into_font().color(&GREY_);
        let msg = empty_note;
        let (w, h) = area.dim_in_pixel();
        let (tw, _) = area.estimate_text_size(msg, &style).msg()?;
        area.draw(&Text::new(
            msg,
            ((w.saturating_sub(tw) / 2) as i32, (h / 2) as i32),
            style,
        ))
        .msg()?;
        return Ok(());
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.85, 14)?;
    Ok(())
}

/// Ranges (east, north) that cover the points with equal metres per pixel
/// on both axes of a plot area of `px` pixels.
pub(super) fn equal_aspect(
    east: (f64, f64),
    north: (f64, f64),
    px: (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    let (mut e0, mut e1) = east;
    let (mut n0, mut n1) = north;
    let (we, wn) = ((e1 - e0).max(1.0), (n1 - n0).max(1.0));
    let m_per_px = (we / px.0).max(wn / px.1);
    let (ce, cn) = (0.5 * (e0 + e1), 0.5 * (n0 + n1));
    e0 = ce - 0.5 * m_per_px * px.0;
    e1 = ce + 0.5 * m_per_px * px.0;
    n0 = cn - 0.5 * m_per_px * px.1;
    n1 = cn + 0.5 * m_per_px * px.1;
    ((e0, e1), (n0, n1))
}

pub(super) const TRAJ_LABEL_X: u32 = 40;
pub(super) const TRAJ_LABEL_Y: u32 = 70;
pub(super) const TRAJ_MARGIN: u32 = 12;
pub(super) const TRAJ_CAPTION: u32 = 34;

/// A North-East chart (East to the right, North up) with equal scales.
pub(super) fn ne_chart<'a, DB: DrawingBackend<ErrorType: 'static>>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    east: (f64, f64),
    north: (f64, f64),
) -> Result<Chart<'a, DB>, DrawFailure> {
    let (w, h) = area.dim_in_pixel();
    let px = (
        f64::from(w.saturating_sub(TRAJ_LABEL_Y + 2 * TRAJ_MARGIN).max(10)),
        f64::from(
            h.saturating_sub(TRAJ_LABEL_X + 2 * TRAJ_MARGIN + TRAJ_CAPTION)
                .max(10),
        ),
    );
    let pad = |(a, b): (f64, f64)| {
        let p = 0.05 * (b - a).max(10.0);
        (a - p, b + p)
    };
    let (e, n) = equal_aspect(pad(east), pad(north), px);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 22).into_font().style(FontStyle::Bold))
        .margin(TRAJ_MARGIN)
        .x_label_area_size(TRAJ_LABEL_X)
        .y_label_area_size(TRAJ_LABEL_Y)
        .build_cartesian_2d(e.0..e.1, n.0..n.1)
        .msg()?;
    draw_mesh(&mut chart, "East (m)", "North (m)")?;
    Ok(chart)
}

/// (min, max) of the finite values; (0, 0) when there is none (a
/// recording without positions), so that an axis can still be built.
pub(super) fn range_of(values: &[&[f64]]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .flat_map(|v| v.iter())
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if lo <= hi {
        (lo, hi)
    } else {
        (0.0, 0.0)
    }
}

/// The path polyline, from the first waypoint through every waypoint and
/// on along the last segment's extension to `extend_to` (North, East).
pub(super) fn path_points(
    waypoints_ne: &[[f64; 2]],
    extend_to: Option<(f64, f64)>,
) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = waypoints_ne.iter().map(|w| (w[1], w[0])).collect();
    if let (Some((n, e)), [.., a, b]) = (extend_to, waypoints_ne) {
        // Project the particle's last position on the last segment's line.
        let (dn, de) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dn * dn + de * de;
        if len2 > 0.0 {
            let s = ((n - a[0]) * dn + (e - a[1]) * de) / len2;
            if s > 1.0 {
                pts.push((a[1] + s * de, a[0] + s * dn));
            }
        }
    }
    pts
}

/// The path and one or more vessel tracks (label, North, East, stroke) on
/// a North-East chart that holds all of them.
pub(super) fn draw_tracks<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    waypoints_ne: &[[f64; 2]],
    tracks: &[(&str, &[f64], &[f64], Stroke)],
) -> Drawn {
    // The route and every track to its far end (with a margin): a track
    // cut at the chart's edge would hide where the vessel went.
    let wp_e: Vec<f64> = waypoints_ne.iter().map(|w| w[1]).collect();
    let wp_n: Vec<f64> = waypoints_ne.iter().map(|w| w[0]).collect();
    let mut es: Vec<&[f64]> = tracks.iter().map(|t| t.2).collect();
    let mut ns: Vec<&[f64]> = tracks.iter().map(|t| t.1).collect();
    es.push(&wp_e);
    ns.push(&wp_n);
    let pad = |(lo, hi): (f64, f64)| (lo - ROUTE_MARGIN_M, hi + ROUTE_MARGIN_M);
    let mut chart = ne_chart(area, title, pad(range_of(&es)), pad(range_of(&ns)))?;
    let far = tracks
        .iter()
        .filter_map(|t| t.1.last().zip(t.2.last()))
        .map(|(n, e)| (*n, *e))
        .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)));
    draw_line(
        &mut chart,
        Some("path"),
        path_points(waypoints_ne, far),
        Stroke::solid(BLACK_, 3),
    )?;
    for &(label, north, east, stroke) in tracks {
        let pts: Vec<(f64, f64)> = east.iter().zip(north).map(|(e, n)| (*e, *n)).collect();
        draw_line(&mut chart, Some(label), pts, stroke)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 0.9, 16)?;
    Ok(())
}

/// Margin around the route in the trajectory panels, m.
const ROUTE_MARGIN_M: f64 = 25.0;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{register_fonts, FONT};

    /// The embedded font renders glyphs into a bitmap: no system font is
    /// involved anywhere.
    #[test]
    fn embedded_font_draws_text_without_system_fonts() {
        register_fonts().unwrap();
        let (w, h) = (200u32, 60u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.draw(&Text::new("θy est. 12.5", (5, 10), (FONT, 24).into_font()))
                .unwrap();
            root.present().unwrap();
        }
        let inked = buf.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        assert!(inked > 200, "only {inked} pixels of text");
        // Anti-aliased glyph edges: grey levels, not just black and white.
        assert!(buf.chunks(3).any(|p| p[0] > 30 && p[0] < 220));
    }

    #[test]
    fn a_polyline_is_cut_where_it_turns_back() {
        // Samples closer than a pixel: a heading that wraps goes down the
        // panel and back up a little in one pixel column, then on right.
        let px = [(0, 0), (0, 100), (0, 97), (50, 97)];
        assert_eq!(split_at_sharp_turns(&px), vec![(0, 1), (1, 3)]);
        // A right angle is kept.
        assert_eq!(
            split_at_sharp_turns(&[(0, 0), (0, 9), (9, 9)]),
            vec![(0, 2)]
        );
        // A gentle curve stays whole; a single point is one piece.
        assert_eq!(
            split_at_sharp_turns(&[(0, 0), (10, 1), (20, 3)]),
            vec![(0, 2)]
        );
        assert_eq!(split_at_sharp_turns(&[(5, 5)]), vec![(0, 0)]);
        // Repeated pixels do not hide a reversal.
        let px = [(0, 0), (0, 50), (0, 50), (0, 0)];
        assert_eq!(split_at_sharp_turns(&px), vec![(0, 1), (1, 3)]);
    }

    /// The Otter route's heading, which wraps through +-180 deg three
    /// times, in a panel the size of the figure page's, in the middle of a
    /// canvas: nothing is inked above or below the panel. (plotters joins
    /// a thick line's segments at an uncapped inner miter; where the
    /// heading wraps, samples closer than a pixel turn back on themselves
    /// and the miter reached into the panels around, before the line was
    /// cut at such turns.)
    #[test]
    fn a_wrapping_heading_stays_inside_its_panel() {
        use adaptive_los_offline::{Scenario, OTTER_SCENARIO_YAML};
        let s = Scenario::from_yaml(OTTER_SCENARIO_YAML).unwrap();
        let mut rec = crate::plot::FigureRecorder::new(&s);
        adaptive_los_offline::run_with(&s, |x| rec.push(x)).unwrap();
        let d = rec.finish();
        register_fonts().unwrap();
        let (w, h) = (600u32, 1050u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            let (_, rest) = root.split_vertically(350);
            let (panel, _) = rest.split_vertically(350);
            let curves = [Curve::solid("psi", &d.psi_deg, BLUE_)];
            time_panel(&panel, "Heading", "deg", &d.t, &curves).unwrap();
            root.present().unwrap();
        }
        let row_inked = |y: u32| {
            (0..w).any(|x| {
                let i = ((y * w + x) * 3) as usize;
                buf[i..i + 3] != [255, 255, 255]
            })
        };
        let outside: Vec<u32> = (0..h)
            .filter(|&y| !(350..700).contains(&y) && row_inked(y))
            .collect();
        assert!(
            outside.is_empty(),
            "inked rows outside the panel: {outside:?}"
        );
        assert!((350..700).any(row_inked));
    }

    #[test]
    fn ticks_and_ranges() {
        assert_eq!(tick(&250.0), "250");
        assert_eq!(tick(&0.25), "0.25");
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(padded_range([1.0, 1.0].iter()), Some((0.9, 1.1)));
        assert_eq!(padded_range([f64::NAN].iter()), None);
        let ((e0, e1), (n0, n1)) = equal_aspect((0.0, 100.0), (0.0, 10.0), (200.0, 100.0));
        assert!(((e1 - e0) / 200.0 - (n1 - n0) / 100.0).abs() < 1e-12);
    }
}
