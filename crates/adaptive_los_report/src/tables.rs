//! The text formats of the report files: the CSV headers and rows of
//! `comparison.csv` and the Monte Carlo `runs.csv`, and the Markdown table
//! `adaptive_los compare` prints. Scripts depend on these names.

use std::fmt::Write as _;

use adaptive_los_studies::compare::LawStats;
use adaptive_los_studies::montecarlo::McRun;
use adaptive_los_studies::sideslip::{SideslipRun, SideslipStats, Variant};

/// Header of `comparison.csv`. `final_xe`, `final_ye` are signed, metres;
/// `rms_ye` metres; `time_ye_0p1m` seconds (empty if |ye| < 0.1 m never
/// holds to the end); `current_speed_error` = |Uc_hat - Uc| at the end, m/s
/// (empty for a law without a current estimate).
pub const COMPARISON_HEADER: &str = "law,final_xe,final_ye,rms_ye,time_ye_0p1m,current_speed_error";

/// Header of `runs.csv`: inputs, then outcomes, one row per run in index
/// order. Units: m/s, metres, degrees, seconds. Empty cells: no convergence
/// time, or no current estimate for the law, or no error.
pub const RUNS_HEADER: &str = "index,current_speed,current_direction_deg,current_direction_rel_path_deg,theta_x,theta_y,start_north,start_east,start_heading_deg,converged,convergence_time,final_xe,final_ye,current_speed_error,current_velocity_error,theta_y_hat_at_bound,alpha_y_saturated,hull_slow_late,heading_lag_late,low_relative_speed,failure,error";

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(String::new, |v| format!("{v:.digits$}"))
}

/// The rows of `comparison.csv` below [`COMPARISON_HEADER`], full precision.
pub fn csv_rows(stats: &[LawStats]) -> Vec<[String; 6]> {
    let full = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:?}"));
    stats
        .iter()
        .map(|s| {
            [
                s.law.name().to_string(),
                full(Some(s.final_xe_m)),
                full(Some(s.final_ye_m)),
                full(Some(s.rms_ye_m)),
                full(s.time_ye_0p1m_s),
                full(s.current_speed_error_m_s),
            ]
        })
        .collect()
}

/// The Markdown table printed by `adaptive_los compare`: final |xe| and
/// |ye|, RMS ye, time to |ye| < 0.1 m (holding to the end) and the current
/// estimate's errors; "-" where a value does not apply or never happened.
pub fn markdown_table(stats: &[LawStats]) -> String {
    let mut out = String::new();
    out.push_str(
        "| law | final abs(xe) (m) | final abs(ye) (m) | RMS ye (m) | t(abs(ye) < 0.1 m) (s) | Uc error (m/s) | beta_c error (deg) |\n",
    );
    out.push_str("|---|---:|---:|---:|---:|---:|---:|\n");
    let dash = |s: String| if s.is_empty() { "-".to_string() } else { s };
    for s in stats {
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.3} | {} | {} | {} |",
            s.law.name(),
            sci_or_fixed(s.final_xe_m.abs()),
            sci_or_fixed(s.final_ye_m.abs()),
            s.rms_ye_m,
            dash(cell(s.time_ye_0p1m_s, 2)),
            dash(
                s.current_speed_error_m_s
                    .map_or_else(String::new, sci_or_fixed)
            ),
            dash(
                s.current_direction_error_deg
                    .map_or_else(String::new, |d| sci_or_fixed(d.abs()))
            ),
        );
    }
    out
}

/// Three decimals, or scientific notation for values below 1e-3.
fn sci_or_fixed(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

/// The cells of one `runs.csv` row ([`RUNS_HEADER`]), full precision.
pub fn csv_row(r: &McRun) -> Vec<String> {
    let f = |v: f64| format!("{v:?}");
    let opt = |v: Option<f64>| v.map_or_else(String::new, f);
    let i = &r.input;
    let o = &r.outcome;
    vec![
        r.index.to_string(),
        f(i.current_speed_m_s),
        f(i.current_direction_deg),
        f(i.direction_rel_path_deg),
        f(i.theta_x_m_s),
        f(i.theta_y_m_s),
        f(i.start_north_m),
        f(i.start_east_m),
        f(i.start_heading_deg),
        o.converged.to_string(),
        opt(o.convergence_time_s),
        f(o.final_xe_m),
        f(o.final_ye_m),
        opt(o.current_speed_error_m_s),
        opt(o.current_velocity_error_m_s),
        o.theta_y_hat_at_bound.to_string(),
        o.alpha_y_saturated.to_string(),
        o.hull_slow_late.to_string(),
        o.heading_lag_late.to_string(),
        o.low_relative_speed.to_string(),
        o.failure()
            .map_or_else(String::new, |f| f.name().to_string()),
        o.error.clone().unwrap_or_default(),
    ]
}

/// Header of `sideslip.csv` (the sideslip ablation, one row per law).
pub const SIDESLIP_HEADER: &str = "eq15,max_abs_ye_in_turns_m,rms_ye_in_turns_m,max_abs_vr_m_s,max_abs_beta_r_deg,final_abs_xe_m,final_abs_ye_m,current_speed_error_m_s,current_direction_error_deg";

/// One row of `sideslip.csv`: `paper` or `without_beta_r`, then the
/// numbers of [`SideslipStats`] in full precision.
pub fn sideslip_row(s: &SideslipStats) -> [String; 9] {
    let name = match s.variant {
        Variant::Paper => "paper",
        Variant::WithoutBetaR => "without_beta_r",
    };
    [
        name.to_string(),
        s.max_ye_in_turns_m.to_string(),
        s.rms_ye_in_turns_m.to_string(),
        s.max_vr_m_s.to_string(),
        s.max_beta_r_deg.to_string(),
        s.final_xe_m.to_string(),
        s.final_ye_m.to_string(),
        s.current_speed_error_m_s.to_string(),
        s.current_direction_error_deg.to_string(),
    ]
}

/// The sideslip ablation side by side, Markdown (`adaptive_los sideslip`).
pub fn sideslip_markdown_table(runs: &[SideslipRun]) -> String {
    let mut t = String::from(
        "| eq. (15) | max \\|ye\\| in turns (m) | RMS ye in turns (m) | max \\|vr\\| (m/s) | max \\|beta_r\\| (deg) | final \\|xe\\|, \\|ye\\| (m) | Uc error (m/s), beta_c error (deg) |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        let s = &r.stats;
        t.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.1} | {:.1e}, {:.1e} | {:.1e}, {:.2} |\n",
            s.variant.label(),
            s.max_ye_in_turns_m,
            s.rms_ye_in_turns_m,
            s.max_vr_m_s,
            s.max_beta_r_deg,
            s.final_xe_m,
            s.final_ye_m,
            s.current_speed_error_m_s,
            s.current_direction_error_deg
        ));
    }
    t
}
