//! The paper-style page of one run (`figures.png` / `figures.svg`): the
//! trajectory with the notes box and the twelve time panels of the paper's
//! Figs. 2-7.

use std::path::Path;

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::{AdaptiveDetail, LawDetail, LawKind};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::extent::{audited, within, Drawing};
use super::style::*;
use super::{
    draw_err, register_fonts, Drawn, OrMessage, PlotError, FIGURE_POINTS, FIGURE_SIZE, FONT,
};
use adaptive_los_offline::{absolute_sideslip_rad, Sample, Scenario, Summary};
use adaptive_los_studies::compare::Thinning;

/// Where the data of a figure page came from, which is what a panel with
/// nothing to draw says of it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum DataSource {
    /// An offline run: what is not there is not computed by its law.
    #[default]
    Simulation,
    /// A recording of the nodes' topics: what is not there (the observer's
    /// internals, a topic not recorded) is not in the recording.
    Recording,
}

impl DataSource {
    /// The note across an empty panel.
    pub fn empty_panel_note(self) -> &'static str {
        match self {
            DataSource::Simulation => NOT_COMPUTED,
            DataSource::Recording => "not in the recording",
        }
    }
}

/// The time histories of one run that the figure page shows, thinned to at
/// most [`FIGURE_POINTS`] points. Values that do not apply to the law (an
/// estimate it does not make) or that a recording does not carry are NaN
/// and are not drawn.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FigureData {
    /// The law that ran.
    pub law: LawKind,
    /// A simulation or a recording (what an empty panel says).
    pub source: DataSource,
    /// Waypoints (North, East), m.
    pub waypoints_ne: Vec<[f64; 2]>,
    /// Time, s.
    pub t: Vec<f64>,
    /// xe and its estimate, m.
    pub xe: Vec<f64>,
    /// xe_hat, m.
    pub xe_hat: Vec<f64>,
    /// True theta_x = Uc cos(beta_c - gamma_p) of the active segment, m/s.
    pub theta_x: Vec<f64>,
    /// theta_x_hat, m/s.
    pub theta_x_hat: Vec<f64>,
    /// ye, m.
    pub ye: Vec<f64>,
    /// ye_hat, m.
    pub ye_hat: Vec<f64>,
    /// True theta_y = Uc sin(beta_c - gamma_p) of the active segment, m/s.
    pub theta_y: Vec<f64>,
    /// theta_y_hat, m/s.
    pub theta_y_hat: Vec<f64>,
    /// Relative surge speed ur, m/s.
    pub ur: Vec<f64>,
    /// Surge reference u_rd, m/s.
    pub u_rd: Vec<f64>,
    /// Heading psi, degrees.
    pub psi_deg: Vec<f64>,
    /// Heading reference psi_d, degrees.
    pub psi_d_deg: Vec<f64>,
    /// True current speed Uc, m/s.
    pub uc: Vec<f64>,
    /// Uc_hat, m/s.
    pub uc_hat: Vec<f64>,
    /// True current direction beta_c, degrees.
    pub beta_c_deg: Vec<f64>,
    /// beta_c_hat, degrees.
    pub beta_c_hat_deg: Vec<f64>,
    /// Relative sideslip beta_r = atan2(vr, ur), degrees.
    pub beta_r_deg: Vec<f64>,
    /// Absolute sideslip beta = course - heading, degrees.
    pub beta_deg: Vec<f64>,
    /// ALOS crab-angle estimate beta_hat, degrees.
    pub beta_hat_deg: Vec<f64>,
    /// alpha_x, m/s.
    pub alpha_x: Vec<f64>,
    /// alpha_y, m.
    pub alpha_y: Vec<f64>,
    /// theta_y_hat / Ur (dimensionless).
    pub theta_y_hat_over_ur: Vec<f64>,
    /// Vessel North, m.
    pub north: Vec<f64>,
    /// Vessel East, m.
    pub east: Vec<f64>,
    /// Virtual particle North, m.
    pub particle_north: Vec<f64>,
    /// Virtual particle East, m.
    pub particle_east: Vec<f64>,
}

/// Collects [`FigureData`] from the samples of a run of `scenario`.
#[derive(Debug, Clone)]
pub struct FigureRecorder {
    scenario: Scenario,
    thin: Thinning,
    data: FigureData,
}

impl FigureRecorder {
    /// A recorder for a run of `scenario` (with its law).
    pub fn new(scenario: &Scenario) -> Self {
        let thin = Thinning::new(scenario, FIGURE_POINTS);
        Self {
            scenario: scenario.clone(),
            thin,
            data: FigureData {
                law: scenario.law,
                waypoints_ne: scenario.waypoints_ned.clone(),
                ..FigureData::default()
            },
        }
    }

    /// Takes one sample (keeps it if the thinning says so).
    pub fn push(&mut self, s: &Sample) {
        if !self.thin.keeps(&self.scenario, s.t_s) {
            return;
        }
        let d = &mut self.data;
        let o = &s.out;
        let v = &s.vessel;
        let truth = self.scenario.current;
        let (theta_x, theta_y) = truth.in_path_frame(o.gamma_p_rad);
        // NaN (not drawn) for what the law does not estimate.
        let a = o.adaptive();
        let est = |f: fn(&AdaptiveDetail) -> f64| a.map_or(f64::NAN, f);
        let ur_total = v.ur_m_s.hypot(v.vr_m_s);
        d.t.push(s.t_s);
        d.xe.push(o.errors.xe_m);
        d.xe_hat.push(est(|a| a.observer.xe_hat_m));
        d.theta_x.push(theta_x);
        d.theta_x_hat.push(est(|a| a.observer.theta_x_hat_m_s));
        d.ye.push(o.errors.ye_m);
        d.ye_hat.push(est(|a| a.observer.ye_hat_m));
        d.theta_y.push(theta_y);
        d.theta_y_hat.push(est(|a| a.observer.theta_y_hat_m_s));
        d.ur.push(v.ur_m_s);
        d.u_rd.push(o.u_rd_m_s);
        d.psi_deg.push(v.heading_rad.to_degrees());
        d.psi_d_deg.push(o.psi_d_rad.to_degrees());
        d.uc.push(truth.speed_m_s);
        d.uc_hat.push(est(|a| a.current.speed_m_s));
        d.beta_c_deg
            .push(wrap_to_pi(truth.direction_deg.to_radians()).to_degrees());
        d.beta_c_hat_deg
            .push(est(|a| a.current.direction_rad.to_degrees()));
        d.beta_r_deg.push(v.vr_m_s.atan2(v.ur_m_s).to_degrees());
        d.beta_deg
            .push(absolute_sideslip_rad(v, truth.velocity_ned_m_s()).to_degrees());
        d.beta_hat_deg.push(match o.detail {
            LawDetail::Alos(a) => a.beta_hat_rad.to_degrees(),
            _ => f64::NAN,
        });
        d.alpha_x.push(est(|a| a.alpha_x_m_s));
        d.alpha_y.push(est(|a| a.alpha_y_m));
        d.theta_y_hat_over_ur.push(match a {
            Some(a) if ur_total > 0.0 => a.observer.theta_y_hat_m_s / ur_total,
            _ => f64::NAN,
        });
        d.north.push(v.position_ned.x);
        d.east.push(v.position_ned.y);
        d.particle_north.push(o.particle_ned.x);
        d.particle_east.push(o.particle_ned.y);
    }

    /// The collected data.
    pub fn finish(self) -> FigureData {
        self.data
    }
}

fn draw_trajectory<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    d: &FigureData,
) -> Drawn {
    let wp_e: Vec<f64> = d.waypoints_ne.iter().map(|w| w[1]).collect();
    let wp_n: Vec<f64> = d.waypoints_ne.iter().map(|w| w[0]).collect();
    let east = range_of(&[&d.east, &d.particle_east, &wp_e]);
    let north = range_of(&[&d.north, &d.particle_north, &wp_n]);
    let mut chart = ne_chart(
        area,
        "North-East trajectory (East right, North up)",
        east,
        north,
    )?;
    let last_particle = d
        .particle_north
        .last()
        .zip(d.particle_east.last())
        .map(|(n, e)| (*n, *e));
    let path = path_points(&d.waypoints_ne, last_particle);
    draw_line(&mut chart, Some("path"), path, Stroke::solid(BLACK_, 2))?;
    let waypoints = within(
        &chart,
        "waypoints",
        d.waypoints_ne.iter().map(|w| (w[1], w[0])).collect(),
    );
    chart
        .draw_series(
            waypoints
                .into_iter()
                .map(|p| Circle::new(p, 4, BLACK.filled())),
        )
        .msg()?;
    let vessel: Vec<(f64, f64)> = d.east.iter().zip(&d.north).map(|(e, n)| (*e, *n)).collect();
    draw_line(&mut chart, Some("vessel"), vessel, Stroke::solid(BLUE_, 2))?;
    // Vessel and particle side by side every 25 s: how far the vessel trails.
    let t_end = d.t.last().copied().unwrap_or(0.0);
    let every_s = if t_end > 200.0 {
        25.0
    } else {
        (t_end / 8.0).max(1.0)
    };
    let mut next = 0.0;
    let mut marks = Vec::new();
    // Only where both are known (a recording may lack the particle).
    let known = |i: usize| {
        [
            d.east[i],
            d.north[i],
            d.particle_east[i],
            d.particle_north[i],
        ]
        .iter()
        .all(|v| v.is_finite())
    };
    for (i, &t) in d.t.iter().enumerate() {
        if t + 1e-9 >= next && known(i) {
            marks.push(i);
            next += every_s;
        }
    }
    chart
        .draw_series(marks.iter().map(|&i| {
            PathElement::new(
                vec![
                    (d.east[i], d.north[i]),
                    (d.particle_east[i], d.particle_north[i]),
                ],
                line_style(GREY_, 1),
            )
        }))
        .msg()?;
    chart
        .draw_series(
            marks
                .iter()
                .map(|&i| Circle::new((d.particle_east[i], d.particle_north[i]), 5, RED_.filled())),
        )
        .msg()?
        .label(format!("virtual particle (every {every_s:.0} s)"))
        .legend(|(x, y)| Circle::new((x + 11, y), 5, RED_.filled()));
    chart
        .draw_series(
            marks
                .iter()
                .map(|&i| Circle::new((d.east[i], d.north[i]), 5, BLUE_.filled())),
        )
        .msg()?
        .label("vessel at the same times")
        .legend(|(x, y)| Circle::new((x + 11, y), 5, BLUE_.filled()));
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 0.9, 15)?;
    Ok(())
}

/// The title and notes in a box at the top left of `area`'s plot region.
fn draw_notes<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    notes: &[String],
) -> Drawn {
    let title_font: TextStyle<'_> = (FONT, 22).into_font().style(FontStyle::Bold).into();
    let note_font: TextStyle<'_> = (FONT, 16).into_font().into();
    let width = notes
        .iter()
        .map(|l| area.estimate_text_size(l, &note_font).map(|(w, _)| w))
        .chain(std::iter::once(
            area.estimate_text_size(title, &title_font).map(|(w, _)| w),
        ))
        .try_fold(0u32, |acc, w| w.map(|w| acc.max(w)))
        .msg()?;
    let (x0, y0) = (
        (TRAJ_LABEL_Y + TRAJ_MARGIN + 12) as i32,
        (TRAJ_CAPTION + TRAJ_MARGIN + 10) as i32,
    );
    let height = 40 + 24 * notes.len() as i32 + 8;
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + width as i32 + 24, y0 + height)],
        WHITE.mix(0.88).filled(),
    ))
    .msg()?;
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + width as i32 + 24, y0 + height)],
        line_style(GREY_, 1),
    ))
    .msg()?;
    area.draw(&Text::new(
        title.to_string(),
        (x0 + 12, y0 + 10),
        title_font,
    ))
    .msg()?;
    for (i, line) in notes.iter().enumerate() {
        area.draw(&Text::new(
            line.clone(),
            (x0 + 12, y0 + 44 + 24 * i as i32),
            note_font.clone(),
        ))
        .msg()?;
    }
    Ok(())
}

fn draw_figure_page<DB: DrawingBackend<ErrorType: 'static>>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    title: &str,
    notes: &[String],
) -> Drawn {
    root.fill(&WHITE).msg()?;
    let (w, h) = root.dim_in_pixel();
    let top_h = h * 30 / 100;
    let (top, bottom) = root.split_vertically(top_h);
    let _ = w;
    draw_trajectory(&top, d)?;
    draw_notes(&top, title, notes)?;
    let cells = bottom.split_evenly((4, 3));
    let t = &d.t;
    let truth = BLACK;
    let est = ORANGE_;
    let panels: [(&str, &str, Vec<Curve<'_>>); 12] = [
        (
            "Along-track error",
            "m",
            vec![
                Curve::solid("xe", &d.xe, BLUE_),
                Curve::dashed("xe est.", &d.xe_hat, est),
            ],
        ),
        (
            "Along-path current θx",
            "m/s",
            vec![
                Curve::solid("θx (true)", &d.theta_x, truth),
                Curve::dashed("θx est.", &d.theta_x_hat, est),
            ],
        ),
        (
            "Cross-track error",
            "m",
            vec![
                Curve::solid("ye", &d.ye, BLUE_),
                Curve::dashed("ye est.", &d.ye_hat, est),
            ],
        ),
        (
            "Cross-path current θy",
            "m/s",
            vec![
                Curve::solid("θy (true)", &d.theta_y, truth),
                Curve::dashed("θy est.", &d.theta_y_hat, est),
            ],
        ),
        (
            "Surge speed",
            "m/s",
            vec![
                Curve::solid("ur", &d.ur, BLUE_),
                Curve::dashed("urd", &d.u_rd, est),
            ],
        ),
        (
            "Heading",
            "deg",
            vec![
                Curve::solid("ψ", &d.psi_deg, BLUE_),
                Curve::dashed("ψd", &d.psi_d_deg, est),
            ],
        ),
        (
            "Current speed",
            "m/s",
            vec![
                Curve::solid("Uc (true)", &d.uc, truth),
                Curve::dashed("Uc est.", &d.uc_hat, est),
            ],
        ),
        (
            "Current direction",
            "deg",
            vec![
                Curve::solid("βc (true)", &d.beta_c_deg, truth),
                Curve::dashed("βc est.", &d.beta_c_hat_deg, est),
            ],
        ),
        (
            "Sideslip",
            "deg",
            vec![
                Curve::solid("relative βr", &d.beta_r_deg, GREEN_),
                Curve::solid("absolute β", &d.beta_deg, BLUE_),
                Curve::dashed("crab est. (ALOS)", &d.beta_hat_deg, est),
            ],
        ),
        (
            "αx = -θx est.",
            "m/s",
            vec![Curve::solid("αx", &d.alpha_x, BLUE_)],
        ),
        (
            "αy (eq. 26)",
            "m",
            vec![Curve::solid("αy", &d.alpha_y, BLUE_)],
        ),
        (
            "θy est. / Ur",
            "ratio",
            vec![Curve::solid("θy est./Ur", &d.theta_y_hat_over_ur, BLUE_)],
        ),
    ];
    for (cell, (title, unit, curves)) in cells.iter().zip(panels.iter()) {
        time_panel_noting(cell, title, unit, t, curves, d.source.empty_panel_note())?;
    }
    Ok(())
}

/// Writes the figure page of one run as PNG and SVG.
///
/// # Errors
/// Font registration, drawing, or writing a file fails; or `data` is empty.
pub fn write_figures(
    png_path: &Path,
    svg_path: &Path,
    data: &FigureData,
    title: &str,
    notes: &[String],
) -> Result<Drawing, PlotError> {
    if data.t.is_empty() {
        return Err(PlotError::Empty("the run has no samples"));
    }
    register_fonts()?;
    let drawing = {
        let root = BitMapBackend::new(png_path, FIGURE_SIZE).into_drawing_area();
        let (drawn, drawing) = audited(|| draw_figure_page(&root, data, title, notes));
        drawn.map_err(draw_err(png_path))?;
        root.present().msg().map_err(draw_err(png_path))?;
        drawing
    };
    // The same page on the same axes: what it shows is what the PNG shows.
    let root = SVGBackend::new(svg_path, FIGURE_SIZE).into_drawing_area();
    draw_figure_page(&root, data, title, notes).map_err(draw_err(svg_path))?;
    root.present().msg().map_err(draw_err(svg_path))?;
    Ok(drawing)
}

/// The text block beside the trajectory on the figure page: scenario, law,
/// final values and how to read the line styles.
pub fn figure_notes(scenario: &Scenario, summary: &Summary) -> Vec<String> {
    let params = scenario.law_params();
    let source = match scenario.law {
        LawKind::Adaptive => "adaptive LOS, Lekkas & Fossen (2014)",
        LawKind::Los => "conventional LOS, eq. (14)",
        LawKind::Ilos => "integral LOS, Borhaug et al. (2008)",
        LawKind::Alos => "ALOS, Fossen et al. (2015)",
    };
    let wps: Vec<String> = scenario
        .waypoints_ned
        .iter()
        .map(|w| format!("({:.0}, {:.0})", w[0], w[1]))
        .collect();
    let gamma_p = scenario
        .path()
        .map(|p| p.gamma_p_rad(0).to_degrees())
        .unwrap_or(f64::NAN);
    let f = &summary.final_values;
    let mut notes = vec![
        format!("law: {} ({source})", scenario.law),
        format!(
            "waypoints (N, E): {} m, γp = {gamma_p:.2}°",
            wps.join(" → ")
        ),
        format!(
            "current: Uc = {:.2} m/s toward βc = {:.1}°",
            scenario.current.speed_m_s, scenario.current.direction_deg
        ),
        format!(
            "start: N = {:.1} m, E = {:.1} m, ψ = {:.1}°",
            scenario.start.north_m, scenario.start.east_m, scenario.start.heading_deg
        ),
        format!(
            "Ut = {:.2} m/s, Δ = {:.0} m, vessel {:?}, dt = {} s",
            params.virtual_speed_m_s(),
            params.lookahead_m(),
            scenario.vessel,
            scenario.dt_s
        )
        .replace("Ideal", "ideal (Remark 1)")
        .replace("Autopilot", "autopilot"),
        format!(
            "at t = {:.0} s: xe = {:.2e} m, ye = {:.2e} m",
            f.t, f.xe, f.ye
        ),
        format!(
            "  urd = {:.3} m/s, ψ = {:.2}°, β = {:.2}°",
            f.u_rd, f.psi_deg, f.beta_deg
        ),
    ];
    if let (Some(s), Some(d)) = (f.current_speed_hat, f.current_direction_hat_deg) {
        notes.push(format!("  Uc est. = {s:.4} m/s, βc est. = {d:.2}°"));
    }
    notes.push(match summary.convergence_time_s.position_0p1m {
        Some(t) => format!("hypot(xe, ye) < 0.1 m from t = {t:.1} s on"),
        None => "hypot(xe, ye) < 0.1 m never holds to the end".to_string(),
    });
    notes.push("solid: true or measured; dashed: estimate or reference".to_string());
    notes
}
