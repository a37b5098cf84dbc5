//! A recording as the figure page of `simulate`: one time axis (the
//! guidance steps' stamps, simulated time), every series taken on it, the
//! rest (the observer's internals, which the node does not publish) NaN.

use std::path::Path;

use adaptive_los_core::{PointNed, VectorNed, VesselState};
use adaptive_los_offline::absolute_sideslip_rad;
use adaptive_los_report::plot::{DataSource, FigureData, FIGURE_POINTS};

use crate::read::{Recording, Timed};
use crate::topics::Topic;
use crate::BagError;

/// Simulated time of every message: its stamp, else that of the stamped
/// message logged nearest to it (a Float64 has no header; the node sends
/// it with the stamped outputs of the same step, the sim with the stamped
/// position), else its log time from the start.
struct Clock {
    /// (log time, stamp) of every stamped message, by log time.
    stamped: Vec<(u64, f64)>,
    start_ns: u64,
}

impl Clock {
    fn of(rec: &Recording) -> Self {
        fn add<T>(out: &mut Vec<(u64, f64)>, s: &[Timed<T>]) {
            out.extend(s.iter().filter_map(|m| m.stamp_s.map(|t| (m.log_ns, t))));
        }
        let mut stamped = Vec::new();
        add(&mut stamped, &rec.position);
        add(&mut stamped, &rec.relative_velocity);
        add(&mut stamped, &rec.tracking_error);
        add(&mut stamped, &rec.current_velocity);
        add(&mut stamped, &rec.current_truth);
        stamped.sort_by_key(|&(log, _)| log);
        Self {
            stamped,
            start_ns: rec.log_span_ns.0,
        }
    }

    fn time<T>(&self, m: &Timed<T>) -> f64 {
        if let Some(t) = m.stamp_s {
            return t;
        }
        let i = self.stamped.partition_point(|&(log, _)| log < m.log_ns);
        let before = i.checked_sub(1).and_then(|j| self.stamped.get(j));
        let nearest = match (before, self.stamped.get(i)) {
            (Some(b), Some(a)) if a.0 - m.log_ns < m.log_ns - b.0 => Some(a),
            (Some(b), _) => Some(b),
            (None, a) => a,
        };
        nearest.map_or_else(
            || 1e-9 * m.log_ns.saturating_sub(self.start_ns) as f64,
            |&(_, t)| t,
        )
    }

    /// A series as (time, value), by time (log order among equal times).
    fn series<T: Copy>(&self, s: &[Timed<T>]) -> Vec<(f64, T)> {
        let mut out: Vec<(f64, T)> = s.iter().map(|m| (self.time(m), m.value)).collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }
}

/// The value of `series` at each time of `grid`: the latest at or before
/// it, if no older than `hold_s`.
fn on_grid<T: Copy>(grid: &[f64], series: &[(f64, T)], hold_s: f64) -> Vec<Option<T>> {
    let mut i = 0;
    grid.iter()
        .map(|&g| {
            while i < series.len() && series[i].0 <= g + 1e-9 {
                i += 1;
            }
            i.checked_sub(1)
                .map(|j| series[j])
                .filter(|(t, _)| g - t <= hold_s)
                .map(|(_, v)| v)
        })
        .collect()
}

fn or_nan<T: Copy>(v: &[Option<T>], f: impl Fn(T) -> f64) -> Vec<f64> {
    v.iter().map(|x| x.map_or(f64::NAN, &f)).collect()
}

/// The virtual particle and the active segment's gamma_p, from the
/// vessel's position and its errors on that segment: p_particle = p -
/// R(gamma_p) (xe, ye) (eq. 2). The active segment is the one, from `from`
/// on, on whose line that point lies; `None` when none does (no particle
/// shown).
fn particle(
    path: &[[f64; 2]],
    p: [f64; 2],
    e: [f64; 2],
    from: &mut usize,
) -> Option<([f64; 2], f64)> {
    let segments = path.len().saturating_sub(1);
    let order = (*from..segments).chain(0..(*from).min(segments));
    for k in order {
        let (a, b) = (path[k], path[k + 1]);
        let (dn, de) = (b[0] - a[0], b[1] - a[1]);
        let len = dn.hypot(de);
        if len == 0.0 {
            continue;
        }
        let gamma_p = de.atan2(dn);
        let (s, c) = gamma_p.sin_cos();
        let q = [p[0] - (c * e[0] - s * e[1]), p[1] - (s * e[0] + c * e[1])];
        let along = (q[0] - a[0]) * c + (q[1] - a[1]) * s;
        let cross = -(q[0] - a[0]) * s + (q[1] - a[1]) * c;
        let tol = 1e-6 * (1.0 + len + e[0].abs() + e[1].abs());
        let last = k + 1 == segments;
        if cross.abs() <= tol && along >= -tol && (last || along <= len + tol) {
            *from = k;
            return Some((q, gamma_p));
        }
    }
    None
}

/// The median spacing of sorted times (0 for fewer than two).
fn median_step(times: &[f64]) -> f64 {
    let mut d: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    d.sort_by(f64::total_cmp);
    d.get(d.len() / 2).copied().unwrap_or(0.0)
}

/// The figure page's data of a recording.
///
/// # Errors
/// The recording has neither tracking errors nor positions to plot.
pub fn figure_data(rec: &Recording) -> Result<FigureData, BagError> {
    let clock = Clock::of(rec);
    let errors = clock.series(&rec.tracking_error);
    let position = clock.series(&rec.position);
    // The time axis: the guidance steps, else the sim's positions.
    let mut steps: Vec<f64> = if errors.is_empty() {
        &position
    } else {
        &errors
    }
    .iter()
    .map(|(t, _)| *t)
    .collect();
    steps.dedup();
    if steps.is_empty() {
        return Err(BagError::NothingToPlot {
            path: rec.path.clone(),
            reason: format!(
                "no {} nor {} topic (topics: {})",
                Topic::TrackingError.name(),
                Topic::Position.name(),
                topic_list(rec, false)
            ),
        });
    }
    let hold_s = (10.0 * median_step(&steps)).max(1.0);
    let stride = steps.len().div_ceil(FIGURE_POINTS).max(1);
    let mut t: Vec<f64> = steps.iter().step_by(stride).copied().collect();
    if t.last() != steps.last() {
        t.extend(steps.last());
    }
    let n = t.len();
    let nan = || vec![f64::NAN; n];
    let at = |s: &[(f64, [f64; 2])]| on_grid(&t, s, hold_s);
    let at1 = |s: &[(f64, f64)]| on_grid(&t, s, hold_s);
    let e = at(&errors);
    let pos = at(&position);
    let vel = at(&clock.series(&rec.relative_velocity));
    let truth = on_grid(&t, &clock.series(&rec.current_truth), f64::INFINITY);
    let speed = at1(&clock.series(&rec.current_speed));
    let dir = at1(&clock.series(&rec.current_direction));
    let cvel = at(&clock.series(&rec.current_velocity));
    // The estimate from speed and direction, else from the vector.
    let uc_hat: Vec<f64> = (0..n)
        .map(|i| {
            speed[i]
                .or(cvel[i].map(|v| v[0].hypot(v[1])))
                .unwrap_or(f64::NAN)
        })
        .collect();
    let beta_c_hat_deg: Vec<f64> = (0..n)
        .map(|i| {
            dir[i]
                .or(cvel[i].map(|v| v[1].atan2(v[0])))
                .map_or(f64::NAN, f64::to_degrees)
        })
        .collect();
    let waypoints_ne = rec.path_ne.clone().unwrap_or_default();
    let mut from = 0;
    let particles: Vec<Option<([f64; 2], f64)>> = (0..n)
        .map(|i| match (pos[i], e[i]) {
            (Some(p), Some(e)) => particle(&waypoints_ne, p, e, &mut from),
            _ => None,
        })
        .collect();
    // In the path frame of the active segment, where it is known: the
    // truth (theta_x, theta_y) and, by eqs. (44)-(45) undone, the
    // observer's (theta_x_hat, theta_y_hat) from the published estimate.
    let in_path_frame = |speed: f64, dir_rad: f64, i: usize| -> [f64; 2] {
        particles[i].map_or([f64::NAN; 2], |(_, gamma_p)| {
            let (s, c) = (dir_rad - gamma_p).sin_cos();
            [speed * c, speed * s]
        })
    };
    let theta: Vec<[f64; 2]> = (0..n)
        .map(|i| match truth[i] {
            Some(v) => in_path_frame(v[0].hypot(v[1]), v[1].atan2(v[0]), i),
            None => [f64::NAN; 2],
        })
        .collect();
    let theta_hat: Vec<[f64; 2]> = (0..n)
        .map(|i| in_path_frame(uc_hat[i], beta_c_hat_deg[i].to_radians(), i))
        .collect();
    let ur_total: Vec<f64> = vel
        .iter()
        .map(|v| v.map_or(f64::NAN, |v| v[0].hypot(v[1])))
        .collect();
    let col = |v: &[[f64; 2]], k: usize| v.iter().map(|x| x[k]).collect::<Vec<f64>>();
    // The absolute sideslip as the simulator takes it: course over ground
    // (the velocity through the water plus the true current) less heading.
    let heading = at1(&clock.series(&rec.heading));
    let beta_deg: Vec<f64> = (0..n)
        .map(|i| match (heading[i], vel[i], truth[i]) {
            (Some(psi), Some([ur, vr]), Some(c)) => {
                let state = VesselState {
                    position_ned: PointNed::origin(),
                    heading_rad: psi,
                    yaw_rate_rad_s: 0.0,
                    ur_m_s: ur,
                    vr_m_s: vr,
                };
                absolute_sideslip_rad(&state, VectorNed::new(c[0], c[1])).to_degrees()
            }
            _ => f64::NAN,
        })
        .collect();
    Ok(FigureData {
        source: DataSource::Recording,
        waypoints_ne,
        xe: or_nan(&e, |v| v[0]),
        ye: or_nan(&e, |v| v[1]),
        xe_hat: nan(),
        theta_x: col(&theta, 0),
        theta_x_hat: col(&theta_hat, 0),
        ye_hat: nan(),
        theta_y: col(&theta, 1),
        theta_y_hat: col(&theta_hat, 1),
        ur: or_nan(&vel, |v| v[0]),
        u_rd: or_nan(&at1(&clock.series(&rec.surge_ref)), |v| v),
        psi_deg: or_nan(&heading, f64::to_degrees),
        psi_d_deg: or_nan(&at1(&clock.series(&rec.heading_ref)), f64::to_degrees),
        uc: or_nan(&truth, |v| v[0].hypot(v[1])),
        uc_hat,
        beta_c_deg: or_nan(&truth, |v| v[1].atan2(v[0]).to_degrees()),
        beta_c_hat_deg,
        beta_r_deg: or_nan(&vel, |v| v[1].atan2(v[0]).to_degrees()),
        beta_deg,
        beta_hat_deg: nan(),
        alpha_x: nan(),
        alpha_y: nan(),
        theta_y_hat_over_ur: (0..n)
            .map(|i| match ur_total[i] {
                u if u > 0.0 => theta_hat[i][1] / u,
                _ => f64::NAN,
            })
            .collect(),
        north: or_nan(&pos, |v| v[0]),
        east: or_nan(&pos, |v| v[1]),
        particle_north: or_nan(&particles, |(p, _)| p[0]),
        particle_east: or_nan(&particles, |(p, _)| p[1]),
        t,
        ..FigureData::default()
    })
}

/// The topics read, by full name (`all`: every topic in the files).
fn topic_list(rec: &Recording, used_only: bool) -> String {
    let names: Vec<&str> = rec
        .topics
        .iter()
        .filter(|t| !used_only || t.used_as.is_some())
        .map(|t| t.name.as_str())
        .collect();
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// The one line `plot` prints: the topics used, the messages, the span.
pub fn summary_line(rec: &Recording) -> String {
    let used = rec.topics.iter().filter(|t| t.used_as.is_some()).count();
    let (a, b) = rec.log_span_ns;
    format!(
        "read {}: {used} of {} topics ({}), {} messages, {:.1} s",
        rec.path.display(),
        Topic::ALL.len(),
        topic_list(rec, true),
        rec.messages,
        1e-9 * b.saturating_sub(a) as f64
    )
}

/// The page's title for a recording.
pub fn figure_title(rec: &Recording) -> String {
    format!(
        "Recording {}: paper-style figures (Figs. 2-7)",
        file_name(&rec.path)
    )
}

fn last_finite(v: &[f64]) -> f64 {
    v.iter()
        .rev()
        .copied()
        .find(|x| x.is_finite())
        .unwrap_or(f64::NAN)
}

/// The text block beside the trajectory: what was read and the final
/// values, as `simulate`'s notes for a run.
pub fn figure_notes(rec: &Recording, d: &FigureData) -> Vec<String> {
    let used = rec.topics.iter().filter(|t| t.used_as.is_some()).count();
    let (t0, t1) = (
        d.t.first().copied().unwrap_or(0.0),
        d.t.last().copied().unwrap_or(0.0),
    );
    let mut notes = vec![
        format!(
            "{} file(s), {used} of the nodes' {} topics, {} messages",
            rec.files.len(),
            Topic::ALL.len(),
            rec.messages
        ),
        format!("stamps t = {t0:.1} to {t1:.1} s"),
        if d.waypoints_ne.is_empty() {
            "path: not in the recording (vessel track only)".to_string()
        } else {
            let wps: Vec<String> = d
                .waypoints_ne
                .iter()
                .map(|w| format!("({:.0}, {:.0})", w[0], w[1]))
                .collect();
            format!("waypoints (N, E): {} m", wps.join(" → "))
        },
    ];
    let uc = last_finite(&d.uc);
    notes.push(if uc.is_finite() {
        format!(
            "current (sim truth): Uc = {uc:.2} m/s toward βc = {:.1}°",
            last_finite(&d.beta_c_deg)
        )
    } else {
        "true current: not in the recording".to_string()
    });
    if rec.outputs_enu {
        notes.push("outputs in ENU (output_frame enu), drawn in NED".to_string());
    }
    notes.push(format!(
        "at t = {t1:.0} s: xe = {:.2e} m, ye = {:.2e} m",
        last_finite(&d.xe),
        last_finite(&d.ye)
    ));
    notes.push(format!(
        "  urd = {:.3} m/s, ψ = {:.2}°",
        last_finite(&d.u_rd),
        last_finite(&d.psi_deg)
    ));
    let uc_hat = last_finite(&d.uc_hat);
    if uc_hat.is_finite() {
        notes.push(format!(
            "  Uc est. = {uc_hat:.4} m/s, βc est. = {:.2}°",
            last_finite(&d.beta_c_hat_deg)
        ));
    }
    notes.push(if d.theta_x_hat.iter().any(|v| v.is_finite()) {
        "θ est.: the published estimate on the recorded path; x̂e, ŷe, α: not in the recording"
            .to_string()
    } else {
        "the observer's internals are not published: not in the recording".to_string()
    });
    notes.push("solid: true or measured; dashed: estimate or reference".to_string());
    notes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_takes_the_latest_value_not_older_than_the_hold() {
        let s = [(0.0, 1.0), (1.0, 2.0), (1.0, 3.0), (5.0, 4.0)];
        let got = on_grid(&[-1.0, 0.0, 0.5, 1.0, 3.0, 5.0], &s, 1.5);
        assert_eq!(
            got,
            [None, Some(1.0), Some(1.0), Some(3.0), None, Some(4.0)]
        );
    }

    #[test]
    fn particle_is_found_on_the_active_segment() {
        let path = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]];
        let mut from = 0;
        // On the first segment (North): 10 m behind, 3 m to starboard (East).
        let (q, g) = particle(&path, [40.0, 3.0], [-10.0, 3.0], &mut from).unwrap();
        assert_eq!(g, 0.0);
        assert!((q[0] - 50.0).abs() < 1e-9 && q[1].abs() < 1e-9 && from == 0);
        // On the second (East): starboard is South.
        let (q, g) = particle(&path, [98.0, 30.0], [-5.0, 2.0], &mut from).unwrap();
        assert_eq!(g, std::f64::consts::FRAC_PI_2);
        assert!((q[0] - 100.0).abs() < 1e-9 && (q[1] - 35.0).abs() < 1e-9 && from == 1);
        // Errors that fit no segment: no particle.
        assert!(particle(&path, [40.0, 3.0], [0.0, 20.0], &mut from).is_none());
        assert!(particle(&[], [0.0, 0.0], [0.0, 0.0], &mut 0).is_none());
    }
}
