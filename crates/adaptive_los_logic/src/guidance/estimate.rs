//! The current estimate with its status, as the node publishes it on
//! `guidance/current/status`: the core's status (docs/EQUATIONS.md,
//! section 10.1) and the node's own reasons to hold it (two sources on an
//! input, no steering).

use adaptive_los_core::{EstimateStatus, LawDetail};

use super::{Activation, GuidanceLogic};
use crate::Level;

/// What the node says about its current estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateReport {
    /// converging, converged, held or invalid.
    pub status: EstimateStatus,
    /// Uncertainty of the current velocity, m/s.
    pub uncertainty_m_s: f64,
    /// Uncertainty of the direction, rad: asin(uncertainty / Uc_hat), or
    /// pi where the uncertainty is as large as the estimate.
    pub direction_uncertainty_rad: f64,
    /// Uc_hat, m/s, and beta_c_hat, rad (NED).
    pub speed_m_s: f64,
    pub direction_rad: f64,
    /// Why, for a human: what holds it, what makes it invalid.
    pub reason: String,
    /// Seconds of adaptation so far.
    pub learned_s: f64,
}

impl EstimateReport {
    /// The diagnostics level of the status: OK only when converged.
    pub fn level(&self) -> Level {
        match self.status {
            EstimateStatus::Converged => Level::Ok,
            EstimateStatus::Converging | EstimateStatus::Held => Level::Warn,
            EstimateStatus::Invalid => Level::Error,
        }
    }

    /// One line: status, value, uncertainty, reason.
    pub fn message(&self) -> String {
        format!(
            "{}: {:.3} m/s toward {:.1} deg (NED), uncertainty {:.3} m/s, {:.1} deg{}",
            self.status.name(),
            self.speed_m_s,
            self.direction_rad.to_degrees(),
            self.uncertainty_m_s,
            self.direction_uncertainty_rad.to_degrees(),
            if self.reason.is_empty() {
                String::new()
            } else {
                format!("; {}", self.reason)
            }
        )
    }
}

impl GuidanceLogic {
    /// The estimate as of the last step; `None` for a law without one or
    /// before the first step.
    pub fn estimate_report(&self, now_s: f64) -> Option<EstimateReport> {
        let out = self.last_output()?;
        let LawDetail::Adaptive(a) = out.detail else {
            return None;
        };
        let q = a.estimate;
        let mut reasons = Vec::new();
        let f = a.following;
        if f.heading_off {
            reasons.push("heading far from psi_d: theta_y_hat held".to_string());
        }
        if f.surge_short && !f.hull_slow {
            reasons.push("ur short of u_rd: theta_x_hat held".to_string());
        }
        if f.hull_slow {
            reasons.push(format!(
                "the hull is slower than u_rd (by {:.2} m/s): the particle waits, at {:.2} m/s",
                f.shortfall_m_s, a.particle_speed_m_s
            ));
        }
        if a.route_complete {
            reasons.push("route complete".to_string());
        }
        if self.sources.mixed(now_s, self.config.input_timeout_s) {
            reasons.push("two publishers on a navigation input: held".to_string());
        }
        if a.current_exceeds_speed && !a.route_complete {
            reasons.push("|theta_y_hat| >= Ur: the assumption |theta_y| < Ur fails".to_string());
        }
        let bound = self.config.law.theta_y_bound_m_s;
        if a.observer.theta_y_hat_m_s.abs() >= bound * (1.0 - 1e-9) {
            reasons.push(format!(
                "theta_y_hat on its bound theta_y_bound_m_s = {bound} m/s"
            ));
        }
        // Not steering: nothing new is learned, whatever the last step said.
        let status = if self.activation != Activation::Active && q.status != EstimateStatus::Invalid
        {
            reasons.push(format!("{}: not steering", self.activation.label()));
            EstimateStatus::Held
        } else {
            q.status
        };
        let c = a.current;
        let direction_uncertainty_rad = if q.uncertainty_m_s < c.speed_m_s {
            (q.uncertainty_m_s / c.speed_m_s).asin()
        } else {
            std::f64::consts::PI
        };
        Some(EstimateReport {
            status,
            uncertainty_m_s: q.uncertainty_m_s,
            direction_uncertainty_rad,
            speed_m_s: c.speed_m_s,
            direction_rad: c.direction_rad,
            reason: reasons.join("; "),
            learned_s: q.learned_s,
        })
    }
}
