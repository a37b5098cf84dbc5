//! What a run ends with: `summary.json`'s final values and convergence
//! times, accumulated sample by sample, and the analytic steady state to
//! compare them with.

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::frames::VectorNed;
use adaptive_los_core::{LawKind, VesselState};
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
}

/// Absolute sideslip beta = course - heading (radians, wrapped).
pub fn absolute_sideslip_rad(state: &VesselState, current_ned_m_s: VectorNed) -> f64 {
    let v = state.ground_velocity_ned(current_ned_m_s);
    wrap_to_pi(v.y.atan2(v.x) - state.heading_rad)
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
        self.last = Some(*s);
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
        })
    }
}

/// Steady state the law must reach on a straight segment: the ground
/// velocity is Ut along gamma_p, so the water-relative velocity is
/// Ut (cos gamma_p, sin gamma_p) - (Vx, Vy). Returns (speed through the
/// water u_rd, heading psi, absolute sideslip beta), m/s and radians.
pub fn analytic_steady_state(
    gamma_p_rad: f64,
    virtual_speed_m_s: f64,
    current_ned_m_s: VectorNed,
) -> (f64, f64, f64) {
    let ground = virtual_speed_m_s * VectorNed::new(gamma_p_rad.cos(), gamma_p_rad.sin());
    let water = ground - current_ned_m_s;
    let psi = water.y.atan2(water.x);
    (water.norm(), psi, wrap_to_pi(gamma_p_rad - psi))
}
