//! What a run ends with: `summary.json`'s final values and convergence
//! times, accumulated sample by sample (the analytic steady state to
//! compare them with is the core's, `closed_loop::analytic_steady_state`).

use adaptive_los_core::closed_loop::absolute_sideslip_rad;
use adaptive_los_core::{AdaptiveDetail, EstimateStatus, LawKind};
use serde::{Deserialize, Serialize};

use super::{CurrentSpec, Sample, Scenario};

/// Final values of a run, in the units of `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalValues {
    /// s
    pub t: f64,
    /// m/s
    pub u_rd: f64,
    /// Heading, degrees.
    pub psi_deg: f64,
    /// Absolute sideslip beta = course - heading, degrees.
    pub beta_deg: f64,
    /// m
    pub xe: f64,
    /// m
    pub ye: f64,
    /// m/s; `None` for a law without a current estimate.
    pub theta_x_hat: Option<f64>,
    /// m/s; `None` for a law without a current estimate.
    pub theta_y_hat: Option<f64>,
    /// m/s; `None` for a law without a current estimate.
    pub current_speed_hat: Option<f64>,
    /// Degrees, flowing toward; `None` for a law without a current estimate.
    pub current_direction_hat_deg: Option<f64>,
}

/// First times after which a condition holds to the end of the run (null if never).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConvergenceTimes {
    /// hypot(xe, ye) < 0.1 m.
    pub position_0p1m: Option<f64>,
    /// |Uc_hat - Uc| < 1 % of Uc (or 0.01 m/s when Uc = 0); null too for a
    /// law without a current estimate.
    pub current_speed_1pct: Option<f64>,
}

/// Contents of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// The guidance law that ran.
    pub law: LawKind,
    /// Values at the last sample.
    #[serde(rename = "final")]
    pub final_values: FinalValues,
    /// Convergence times.
    pub convergence_time_s: ConvergenceTimes,
    /// The true current, for comparison.
    pub current_truth: CurrentSpec,
    /// What the rules beyond the paper did (docs/EQUATIONS.md 10.1), and
    /// what the estimate is worth; absent when no rule acted (the paper's
    /// law ran as printed), so such a run's file is the paper's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasibility: Option<Feasibility>,
}

/// How far the vessel could do what the law asked, over a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Feasibility {
    /// The estimate's status at the end: converging, converged, held or
    /// invalid.
    pub estimate_status: String,
    /// Its uncertainty at the end, m/s.
    pub estimate_uncertainty_m_s: f64,
    /// Time u_rd was clipped by its limits, s.
    pub u_rd_limited_s: f64,
    /// Time the hull was found slower than u_rd (the particle moved at
    /// the hull's speed), s.
    pub hull_slow_s: f64,
    /// Time adaptation was held (the vessel did not follow), s.
    pub held_s: f64,
    /// How far the particle waited for the vessel, m.
    pub particle_waited_m: f64,
    /// The particle's slowest speed, m/s (Ut: it never waited).
    pub particle_min_speed_m_s: f64,
    /// When the route completed (`end_of_path: stop`), s.
    pub route_complete_t_s: Option<f64>,
    /// For a human: what happened and what it means.
    pub note: String,
}

/// Tracks "first time after which `cond` holds to the end".
#[derive(Debug, Clone, Copy, Default)]
pub struct SinceTime(pub Option<f64>);

impl SinceTime {
    /// Takes the condition at `t_s`.
    pub fn update(&mut self, t_s: f64, cond: bool) {
        match (cond, self.0) {
            (true, None) => self.0 = Some(t_s),
            (false, _) => self.0 = None,
            _ => {}
        }
    }
}

/// Accumulates a [`Summary`] sample by sample, without storing the run.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    scenario: String,
    law: LawKind,
    current: CurrentSpec,
    last: Option<Sample>,
    position: SinceTime,
    speed: SinceTime,
    /// Seconds limited, hull slow, held; slowest particle; completion.
    limited_s: f64,
    hull_slow_s: f64,
    held_s: f64,
    min_particle_m_s: f64,
    complete_t_s: Option<f64>,
    dt_s: f64,
    virtual_speed_m_s: f64,
}

impl SummaryBuilder {
    /// A builder for `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            scenario: scenario.name.clone(),
            law: scenario.law,
            current: scenario.current,
            last: None,
            position: SinceTime::default(),
            speed: SinceTime::default(),
            limited_s: 0.0,
            hull_slow_s: 0.0,
            held_s: 0.0,
            min_particle_m_s: f64::INFINITY,
            complete_t_s: None,
            dt_s: scenario.dt_s,
            virtual_speed_m_s: scenario.guidance.virtual_speed_m_s,
        }
    }

    /// Takes one sample.
    pub fn push(&mut self, s: &Sample) {
        let e = s.out.errors;
        self.position.update(s.t_s, e.xe_m.hypot(e.ye_m) < 0.1);
        let uc = self.current.speed_m_s;
        let tol = if uc > 0.0 { 0.01 * uc } else { 0.01 };
        if let Some(c) = s.out.current() {
            self.speed.update(s.t_s, (c.speed_m_s - uc).abs() < tol);
        }
        if let Some(a) = s.out.adaptive() {
            let dt = self.dt_s;
            self.limited_s += if a.u_rd_limited { dt } else { 0.0 };
            self.hull_slow_s += if a.following.hull_slow { dt } else { 0.0 };
            let held = a.estimate.status == EstimateStatus::Held;
            self.held_s += if held { dt } else { 0.0 };
            self.min_particle_m_s = self.min_particle_m_s.min(a.particle_speed_m_s);
            if a.route_complete && self.complete_t_s.is_none() {
                self.complete_t_s = Some(s.t_s);
            }
        }
        self.last = Some(*s);
    }

    /// The feasibility block, when a rule acted.
    fn feasibility(&self, a: &AdaptiveDetail) -> Option<Feasibility> {
        let acted = self.limited_s > 0.0
            || self.hull_slow_s > 0.0
            || self.held_s > 0.0
            || a.particle_lag_m != 0.0
            || self.complete_t_s.is_some();
        if !acted {
            return None;
        }
        let q = a.estimate;
        let mut note = Vec::new();
        if self.hull_slow_s > 0.0 || a.particle_lag_m > 0.0 {
            note.push(format!(
                "the vessel could not make u_rd (slow hull {:.1} s, u_rd limited {:.1} s): the particle waited {:.1} m, at {:.2} m/s at its slowest against Ut = {} m/s",
                self.hull_slow_s,
                self.limited_s,
                a.particle_lag_m,
                self.min_particle_m_s,
                self.virtual_speed_m_s
            ));
        }
        if self.held_s > 0.0 {
            note.push(format!(
                "adaptation held {:.1} s (the vessel off its references)",
                self.held_s
            ));
        }
        if let Some(t) = self.complete_t_s {
            note.push(format!("route complete at {t:.1} s"));
        }
        note.push(format!(
            "the current estimate ends {} (uncertainty {:.2e} m/s)",
            q.status.name(),
            q.uncertainty_m_s
        ));
        Some(Feasibility {
            estimate_status: q.status.name().to_string(),
            estimate_uncertainty_m_s: q.uncertainty_m_s,
            u_rd_limited_s: self.limited_s,
            hull_slow_s: self.hull_slow_s,
            held_s: self.held_s,
            particle_waited_m: a.particle_lag_m,
            particle_min_speed_m_s: self.min_particle_m_s,
            route_complete_t_s: self.complete_t_s,
            note: note.join("; "),
        })
    }

    /// The summary, or `None` before the first sample.
    pub fn finish(&self) -> Option<Summary> {
        let s = self.last?;
        let o = &s.out;
        let adaptive = o.adaptive();
        Some(Summary {
            scenario: self.scenario.clone(),
            law: self.law,
            final_values: FinalValues {
                t: s.t_s,
                u_rd: o.u_rd_m_s,
                psi_deg: s.vessel.heading_rad.to_degrees(),
                beta_deg: absolute_sideslip_rad(&s.vessel, self.current.velocity_ned_m_s())
                    .to_degrees(),
                xe: o.errors.xe_m,
                ye: o.errors.ye_m,
                theta_x_hat: adaptive.map(|d| d.observer.theta_x_hat_m_s),
                theta_y_hat: adaptive.map(|d| d.observer.theta_y_hat_m_s),
                current_speed_hat: adaptive.map(|d| d.current.speed_m_s),
                current_direction_hat_deg: adaptive.map(|d| d.current.direction_rad.to_degrees()),
            },
            convergence_time_s: ConvergenceTimes {
                position_0p1m: self.position.0,
                current_speed_1pct: self.speed.0,
            },
            current_truth: self.current,
            feasibility: adaptive.and_then(|a| self.feasibility(a)),
        })
    }
}
