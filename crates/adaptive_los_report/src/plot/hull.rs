//! Figures of a run with a hull: `hull.png` (trajectory, sway, thrust,
//! current estimate) and `sideslip.png` (the paper's law against beta_r
//! dropped from eq. (15)).

use std::path::Path;

use adaptive_los_core::angle::wrap_to_pi;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::extent::{audited, Drawing};
use super::style::*;
use super::{draw_err, register_fonts, Drawn, OrMessage, PlotError, COMPARISON_SIZE, FONT};
use adaptive_los_offline::{Sample, Scenario};
use adaptive_los_studies::compare::Thinning;
use adaptive_los_studies::sideslip::{SideslipRun, Variant};

/// Pixel size of `hull.png`.
pub const HULL_SIZE: (u32, u32) = (1800, 1500);

/// The time histories `hull.png` shows, thinned.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HullData {
    /// Waypoints (North, East), m.
    pub waypoints_ne: Vec<[f64; 2]>,
    /// Time, s.
    pub t: Vec<f64>,
    /// Vessel North, m.
    pub north: Vec<f64>,
    /// Vessel East, m.
    pub east: Vec<f64>,
    /// Relative surge speed ur and its reference u_rd, m/s.
    pub ur: Vec<f64>,
    /// u_rd, m/s.
    pub u_rd: Vec<f64>,
    /// Relative sway speed vr, m/s.
    pub vr: Vec<f64>,
    /// Relative sideslip beta_r = atan2(vr, ur), degrees.
    pub beta_r_deg: Vec<f64>,
    /// Delivered thrust per thruster, N (one series per thruster).
    pub thrust_n: Vec<Vec<f64>>,
    /// True current speed and its estimate, m/s.
    pub uc: Vec<f64>,
    /// Uc_hat, m/s (NaN for a law without an estimate).
    pub uc_hat: Vec<f64>,
    /// True beta_c, degrees.
    pub beta_c_deg: Vec<f64>,
    /// beta_c_hat, degrees.
    pub beta_c_hat_deg: Vec<f64>,
}

/// Collects [`HullData`] from the samples of a run of `scenario`.
#[derive(Debug, Clone)]
pub struct HullRecorder {
    scenario: Scenario,
    thin: Thinning,
    data: HullData,
}

impl HullRecorder {
    /// A recorder for a run of `scenario`, whose hull has `thrusters`
    /// thrusters.
    pub fn new(scenario: &Scenario, thrusters: usize) -> Self {
        Self {
            scenario: scenario.clone(),
            thin: Thinning::new(scenario, super::FIGURE_POINTS),
            data: HullData {
                waypoints_ne: scenario.waypoints_ned.clone(),
                thrust_n: vec![Vec::new(); thrusters],
                ..HullData::default()
            },
        }
    }

    /// Takes one sample (keeps it if the thinning says so).
    pub fn push(&mut self, s: &Sample) {
        if !self.thin.keeps(&self.scenario, s.t_s) {
            return;
        }
        let d = &mut self.data;
        let v = &s.vessel;
        let truth = self.scenario.current;
        let c = s.out.current();
        d.t.push(s.t_s);
        d.north.push(v.position_ned.x);
        d.east.push(v.position_ned.y);
        d.ur.push(v.ur_m_s);
        d.u_rd.push(s.out.u_rd_m_s);
        d.vr.push(v.vr_m_s);
        d.beta_r_deg.push(v.vr_m_s.atan2(v.ur_m_s).to_degrees());
        for (k, series) in d.thrust_n.iter_mut().enumerate() {
            series.push(s.thrust_n.map_or(f64::NAN, |t| t[k]));
        }
        d.uc.push(truth.speed_m_s);
        d.uc_hat.push(c.map_or(f64::NAN, |c| c.speed_m_s));
        d.beta_c_deg
            .push(wrap_to_pi(truth.direction_deg.to_radians()).to_degrees());
        d.beta_c_hat_deg
            .push(c.map_or(f64::NAN, |c| c.direction_rad.to_degrees()));
    }

    /// The collected data.
    pub fn finish(self) -> HullData {
        self.data
    }
}

fn draw_title<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Drawn {
    let (w, _) = area.dim_in_pixel();
    let style: TextStyle<'_> = (FONT, 26).into_font().style(FontStyle::Bold).into();
    let (tw, _) = area.estimate_text_size(title, &style).msg()?;
    area.draw(&Text::new(
        title.to_string(),
        ((w.saturating_sub(tw) / 2) as i32, 12),
        style,
    ))
    .msg()
}

const THRUSTER_COLORS: [RGBColor; 4] = [BLUE_, ORANGE_, GREEN_, PURPLE_];

fn draw_hull<DB: DrawingBackend<ErrorType: 'static>>(
    root: &DrawingArea<DB, Shift>,
    d: &HullData,
    title: &str,
) -> Drawn {
    root.fill(&WHITE).msg()?;
    let (w, _) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(48);
    draw_title(&head, title)?;
    let (left, right) = body.split_horizontally(w * 2 / 5);
    draw_tracks(
        &left,
        "Trajectory (East right, North up)",
        &d.waypoints_ne,
        &[("vessel", &d.north, &d.east, Stroke::solid(BLUE_, 2))],
    )?;
    let panels = right.split_evenly((4, 1));
    time_panel(
        &panels[0],
        "Relative surge speed",
        "m/s",
        &d.t,
        &[
            Curve::solid("ur", &d.ur, BLUE_),
            Curve::dashed("u_rd", &d.u_rd, ORANGE_),
        ],
    )?;
    time_panel(
        &panels[1],
        "Sway: vr (m/s) and beta_r = atan2(vr, ur) (deg / 10)",
        "",
        &d.t,
        &[
            Curve::solid("vr (m/s)", &d.vr, BLUE_),
            Curve::dashed(
                "beta_r (deg / 10)",
                &d.beta_r_deg.iter().map(|b| b / 10.0).collect::<Vec<_>>(),
                GREEN_,
            ),
        ],
    )?;
    let labels: Vec<String> = (1..=d.thrust_n.len())
        .map(|k| format!("thruster {k}"))
        .collect();
    let thrust: Vec<Curve<'_>> = d
        .thrust_n
        .iter()
        .zip(&labels)
        .zip(THRUSTER_COLORS.iter().cycle())
        .map(|((ys, label), color)| Curve::solid(label, ys, *color))
        .collect();
    time_panel(&panels[2], "Delivered thrust", "N", &d.t, &thrust)?;
    let (speed, direction) = panels[3].split_horizontally((w - w * 2 / 5) / 2);
    time_panel(
        &speed,
        "Current speed",
        "m/s",
        &d.t,
        &[
            Curve::solid("Uc (true)", &d.uc, BLACK_),
            Curve::dashed("Uc est.", &d.uc_hat, ORANGE_),
        ],
    )?;
    time_panel(
        &direction,
        "Current direction",
        "deg",
        &d.t,
        &[
            Curve::solid("beta_c (true)", &d.beta_c_deg, BLACK_),
            Curve::dashed("beta_c est.", &d.beta_c_hat_deg, ORANGE_),
        ],
    )?;
    Ok(())
}

/// Writes `hull.png`: trajectory, surge, sway and sideslip, thrust and the
/// current estimate of one run with a hull.
///
/// # Errors
/// Font registration, drawing or writing fails; or there is no sample.
pub fn write_hull_png(path: &Path, data: &HullData, title: &str) -> Result<Drawing, PlotError> {
    if data.t.is_empty() {
        return Err(PlotError::Empty("no samples"));
    }
    register_fonts()?;
    let root = BitMapBackend::new(path, HULL_SIZE).into_drawing_area();
    let (drawn, drawing) = audited(|| draw_hull(&root, data, title));
    drawn.map_err(draw_err(path))?;
    root.present().msg().map_err(draw_err(path))?;
    Ok(drawing)
}

fn variant_color(v: Variant) -> RGBColor {
    match v {
        Variant::Paper => BLUE_,
        Variant::WithoutBetaR => RED_,
    }
}

fn draw_sideslip<DB: DrawingBackend<ErrorType: 'static>>(
    root: &DrawingArea<DB, Shift>,
    runs: &[SideslipRun],
    waypoints_ne: &[[f64; 2]],
    title: &str,
) -> Drawn {
    root.fill(&WHITE).msg()?;
    let (w, _) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(48);
    draw_title(&head, title)?;
    let (left, right) = body.split_horizontally(w * 2 / 5);
    let tracks: Vec<(&str, &[f64], &[f64], Stroke)> = runs
        .iter()
        .map(|r| {
            (
                r.stats.variant.label(),
                r.trace.north_m.as_slice(),
                r.trace.east_m.as_slice(),
                Stroke::solid(variant_color(r.stats.variant), 2),
            )
        })
        .collect();
    draw_tracks(&left, "Trajectories", waypoints_ne, &tracks)?;
    let (ye, beta) = right.split_vertically(body.dim_in_pixel().1 / 2);
    let Some(first) = runs.first() else {
        return Err("no runs".into());
    };
    // One curve per variant of the field `pick` of its trace.
    let curves = |pick: fn(&SideslipRun) -> &[f64]| -> Vec<Curve<'_>> {
        runs.iter()
            .map(|r| {
                Curve::solid(
                    r.stats.variant.label(),
                    pick(r),
                    variant_color(r.stats.variant),
                )
            })
            .collect()
    };
    time_panel(
        &ye,
        "Cross-track error ye",
        "m",
        &first.trace.t_s,
        &curves(|r| &r.trace.ye_m),
    )?;
    time_panel(
        &beta,
        "Relative sideslip beta_r = atan2(vr, ur)",
        "deg",
        &first.trace.t_s,
        &curves(|r| &r.trace.beta_r_deg),
    )
}

/// Writes `sideslip.png`: trajectories, ye and beta_r of the paper's law
/// and of the law with beta_r dropped from eq. (15).
///
/// # Errors
/// Font registration, drawing or writing fails; or `runs` is empty.
pub fn write_sideslip_png(
    path: &Path,
    runs: &[SideslipRun],
    scenario: &Scenario,
    title: &str,
) -> Result<Drawing, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::Empty("no run"));
    }
    register_fonts()?;
    let root = BitMapBackend::new(path, COMPARISON_SIZE).into_drawing_area();
    let (drawn, drawing) = audited(|| draw_sideslip(&root, runs, &scenario.waypoints_ned, title));
    drawn.map_err(draw_err(path))?;
    root.present().msg().map_err(draw_err(path))?;
    Ok(drawing)
}
