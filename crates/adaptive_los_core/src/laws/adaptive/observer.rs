//! The cross-track observer and adaptation law (17)-(18) and the
//! along-track observer (39)-(40) of docs/EQUATIONS.md, and their
//! integration over one interval between measurements.

use super::params::AdaptiveLosParams;
use super::references::alpha_y_m;
use super::state::{Drive, ObserverState};
use crate::math::{fast_hypot, project, rk4_with_input, substeps};

pub(crate) use super::params::rate_floor_per_s;

/// Which adaptation laws are held over an interval (docs/EQUATIONS.md,
/// section 10.1): a held estimate keeps its value instead of learning
/// from a step its model does not describe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Hold {
    /// (38) does not hold: theta_x_hat' = 0 (anti-windup).
    pub theta_x: bool,
    /// (16) does not hold (psi far from psi_d): theta_y_hat' = 0.
    pub theta_y: bool,
}

impl Hold {
    pub fn any(self) -> bool {
        self.theta_x || self.theta_y
    }
}

/// Right-hand sides of eqs. (17), (18), (39), (40), with the adaptation
/// laws (18), (40) held as `hold` says.
fn rates(p: &AdaptiveLosParams, o: &ObserverState, d: &Drive, hold: Hold) -> ObserverState {
    let ur_total = d.relative_speed_m_s();
    let alpha_y = alpha_y_m(p, o.theta_y_hat_m_s, ur_total);
    let e = d.ye_m + alpha_y;
    let ye_tilde = d.ye_m - o.ye_hat_m;
    let xe_tilde = d.xe_m - o.xe_hat_m;
    let alpha_x = -o.theta_x_hat_m_s;
    ObserverState {
        // eq. (17): numerator with ye_hat, root with ye.
        ye_hat_m: -ur_total * (o.ye_hat_m + alpha_y) / fast_hypot(p.lookahead_m, e)
            + o.theta_y_hat_m_s
            + p.k1 * ye_tilde,
        // eq. (18), corrected sign; held while psi is far from psi_d.
        theta_y_hat_m_s: if hold.theta_y {
            0.0
        } else {
            project(o.theta_y_hat_m_s, p.k2 * ye_tilde, p.theta_y_bound_m_s)
        },
        // eq. (39)
        xe_hat_m: -p.kx * o.xe_hat_m + o.theta_x_hat_m_s + alpha_x + p.k3 * xe_tilde,
        // eq. (40); held while (38) does not hold.
        theta_x_hat_m_s: if hold.theta_x { 0.0 } else { p.k4 * xe_tilde },
    }
}

/// Integrates the observers over `dt_s` from the drive `d0` to `d1`,
/// interpolated linearly between the two samples, with RK4 sub-steps sized
/// to the fastest observer rate k1 + Ur / Delta (or `rate_floor_per_s`).
/// theta_y_hat is put back inside the projection bound after every
/// sub-step.
pub(crate) fn integrate(
    p: &AdaptiveLosParams,
    rate_floor_per_s: f64,
    o: &ObserverState,
    d0: &Drive,
    d1: &Drive,
    dt_s: f64,
    hold: Hold,
) -> ObserverState {
    let ur_max = d0.relative_speed_m_s().max(d1.relative_speed_m_s());
    let fastest = (p.k1 + ur_max / p.lookahead_m).max(rate_floor_per_s);
    let n = substeps(dt_s, fastest);
    let m = p.theta_y_bound_m_s;
    let x = rk4_with_input(
        o.to_vector(),
        dt_s / n as f64,
        n,
        |k| match k {
            0 => *d0,
            k if k == n => *d1,
            k => Drive::lerp(d0, d1, k as f64 / n as f64),
        },
        |a, b| Drive::lerp(a, b, 0.5),
        |x, d| rates(p, &ObserverState::from_vector(x), d, hold).to_vector(),
        |mut x| {
            // The continuous projection can be overshot by a discrete step.
            x[3] = x[3].clamp(-m, m);
            x
        },
    );
    ObserverState::from_vector(&x)
}
