//! How sure the current estimate is after a step, and its status
//! (docs/EQUATIONS.md, section 10.1).

use super::observer::Hold;
use super::references;
use super::state::Drive;
use super::trust::EstimateStatus;
use super::{AdaptiveDetail, AdaptiveLos, LawState};

impl AdaptiveLos {
    /// The uncertainty figure of section 10.1 after this step: on the slow
    /// manifold of (41), theta_x - theta_x_hat = (kx + k3 + lambda_slow)
    /// (xe - xe_hat), at most (kx + k3) (xe - xe_hat); likewise across,
    /// from (16)-(17), with the rate k1 + Ur / sqrt(Delta^2 + e^2). Their
    /// norm, as an envelope that decays over `follow_window_s`, so that a
    /// zero crossing of an oscillating innovation does not read as
    /// certainty.
    pub(super) fn spread_m_s(&self, st: &LawState, d: &Drive, dt_s: f64) -> f64 {
        let p = &self.params;
        let o = &st.observer;
        let alpha_y = references::alpha_y_m(p, o.theta_y_hat_m_s, d.relative_speed_m_s());
        let rate_y = p.k1 + d.relative_speed_m_s() / p.lookahead_m.hypot(d.ye_m + alpha_y);
        let now = ((p.kx + p.k3) * (d.xe_m - o.xe_hat_m)).hypot(rate_y * (d.ye_m - o.ye_hat_m));
        now.max(st.spread_m_s * (-dt_s / p.follow_window_s).exp())
    }

    /// The estimate's status after a step (section 10.1).
    pub(super) fn status(
        &self,
        st: &LawState,
        d: &AdaptiveDetail,
        hold: Hold,
        parked: bool,
    ) -> EstimateStatus {
        let p = &self.params;
        let on_bound = d.observer.theta_y_hat_m_s.abs() >= p.theta_y_bound_m_s * (1.0 - 1e-9);
        // A stopped vessel (route complete) has Ur = 0 by design, and a
        // vessel at rest that has learned no cross current is no news.
        let too_fast = d.current_exceeds_speed
            && !st.route_complete
            && d.observer.theta_y_hat_m_s.abs() > p.epsilon_m_s;
        if on_bound || too_fast || !st.spread_m_s.is_finite() {
            EstimateStatus::Invalid
        } else if hold.any() || parked || st.route_complete {
            EstimateStatus::Held
        } else if st.spread_m_s < p.converged_tol_m_s && st.learned_s >= p.follow_window_s {
            EstimateStatus::Converged
        } else {
            EstimateStatus::Converging
        }
    }
}
