//! The states the paper's law integrates and the signals that drive them.

use nalgebra::Vector4;

use crate::math::fast_hypot;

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
    pub(crate) fn to_vector(self) -> Vector4<f64> {
        Vector4::new(
            self.xe_hat_m,
            self.ye_hat_m,
            self.theta_x_hat_m_s,
            self.theta_y_hat_m_s,
        )
    }

    pub(crate) fn from_vector(x: &Vector4<f64>) -> Self {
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
    pub(crate) fn lerp(a: &Drive, b: &Drive, tau: f64) -> Drive {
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
