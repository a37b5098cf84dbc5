//! The cross-track observer and adaptation law (17)-(18) and the
//! along-track observer (39)-(40) of docs/EQUATIONS.md, and their
//! integration over one interval between measurements.

use nalgebra::Vector4;

use super::params::AdaptiveLosParams;
use super::references::alpha_y_m;
use crate::math::{fast_hypot, project, rk4_with_input, substeps};

/// States of the two observers, in the path frame of the active segment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObserverState {
    /// Estimated along-track error xe_hat, eq. (39), metres.
    pub xe_hat_m: f64,
    /// Estimated cross-track error ye_hat, eq. (17), metres.
    pub ye_hat_m: f64,
    /// Estimated along-path current theta_x_hat, eq. (40), m/s.
    pub theta_x_hat_m_s: f64,
    /// Estimated cross-path current theta_y_hat, eq. (18), m/s.
    pub theta_y_hat_m_s: f64,
}

impl ObserverState {
    /// (xe_hat, ye_hat, theta_x_hat, theta_y_hat) as one vector for the integrator.
    fn to_vector(self) -> Vector4<f64> {
        Vector4::new(
            self.xe_hat_m,
            self.ye_hat_m,
            self.theta_x_hat_m_s,
            self.theta_y_hat_m_s,
        )
    }

    fn from_vector(x: &Vector4<f64>) -> Self {
        Self {
            xe_hat_m: x[0],
            ye_hat_m: x[1],
            theta_x_hat_m_s: x[2],
            theta_y_hat_m_s: x[3],
        }
    }
}

/// Measured signals that drive the observers over one interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Drive {
    pub xe_m: f64,
    pub ye_m: f64,
    pub ur_m_s: f64,
    pub vr_m_s: f64,
}

impl Drive {
    fn lerp(a: &Drive, b: &Drive, tau: f64) -> Drive {
        let l = |x: f64, y: f64| x + (y - x) * tau;
        Drive {
            xe_m: l(a.xe_m, b.xe_m),
            ye_m: l(a.ye_m, b.ye_m),
            ur_m_s: l(a.ur_m_s, b.ur_m_s),
            vr_m_s: l(a.vr_m_s, b.vr_m_s),
        }
    }

    /// Ur = hypot(ur, vr), eq. (4).
    pub fn relative_speed_m_s(&self) -> f64 {
        fast_hypot(self.ur_m_s, self.vr_m_s)
    }
}

/// max(kx + k3, sqrt(k2), sqrt(|k4|), 1), 1/s: the speed-independent part
/// of the fastest observer rate, which sizes the RK4 sub-steps.
pub(crate) fn rate_floor_per_s(p: &AdaptiveLosParams) -> f64 {
    (p.kx + p.k3)
        .max(p.k2.sqrt())
        .max(p.k4.abs().sqrt())
        .max(1.0)
}

/// Right-hand sides of eqs. (17), (18), (39), (40). `freeze_theta_x`: u_rd
/// is limited, eq. (38) does not hold, and theta_x_hat would wind up.
fn rates(
    p: &AdaptiveLosParams,
    o: &ObserverState,
    d: &Drive,
    freeze_theta_x: bool,
) -> ObserverState {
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
        // eq. (18), corrected sign.
        theta_y_hat_m_s: project(o.theta_y_hat_m_s, p.k2 * ye_tilde, p.theta_y_bound_m_s),
        // eq. (39)
        xe_hat_m: -p.kx * o.xe_hat_m + o.theta_x_hat_m_s + alpha_x + p.k3 * xe_tilde,
        // eq. (40); frozen while u_rd is limited.
        theta_x_hat_m_s: if freeze_theta_x { 0.0 } else { p.k4 * xe_tilde },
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
    freeze_theta_x: bool,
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
        |x, d| rates(p, &ObserverState::from_vector(x), d, freeze_theta_x).to_vector(),
        |mut x| {
            // The continuous projection can be overshot by a discrete step.
            x[3] = x[3].clamp(-m, m);
            x
        },
    );
    ObserverState::from_vector(&x)
}
