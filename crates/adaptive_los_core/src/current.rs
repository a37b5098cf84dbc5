//! The ocean current in NED and in the path frame: eqs. (13), (42)-(45)
//! of docs/EQUATIONS.md.

use crate::angle::wrap_to_pi;
use crate::frames::{unit_ned, VectorNed};
use crate::math::fast_hypot;

/// Eqs. (13), (42)-(43): the path-frame components (theta_x along,
/// theta_y across, m/s) of a current of speed `speed_m_s` flowing toward
/// `direction_rad` (clockwise from North), for a segment of angle
/// `gamma_p_rad`.
pub fn in_path_frame(speed_m_s: f64, direction_rad: f64, gamma_p_rad: f64) -> (f64, f64) {
    let rel = direction_rad - gamma_p_rad;
    (speed_m_s * rel.cos(), speed_m_s * rel.sin())
}

/// An ocean current estimate in NED, eqs. (44)-(45).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentEstimate {
    /// Uc_hat, eq. (44), m/s.
    pub speed_m_s: f64,
    /// beta_c_hat, eq. (45): direction the current flows toward, radians
    /// clockwise from North, in (-pi, pi].
    pub direction_rad: f64,
    /// (Vx_hat North, Vy_hat East), m/s.
    pub velocity_ned_m_s: VectorNed,
}

impl CurrentEstimate {
    /// Eqs. (44)-(45): rotate the path-frame estimate into NED.
    pub fn from_path_frame(theta_x_m_s: f64, theta_y_m_s: f64, gamma_p_rad: f64) -> Self {
        let speed_m_s = fast_hypot(theta_x_m_s, theta_y_m_s);
        let direction_rad = wrap_to_pi(gamma_p_rad + theta_y_m_s.atan2(theta_x_m_s));
        Self {
            speed_m_s,
            direction_rad,
            velocity_ned_m_s: speed_m_s * unit_ned(direction_rad),
        }
    }

    /// As [`from_path_frame`](Self::from_path_frame), with the segment's unit
    /// tangent (cos gamma_p, sin gamma_p) already known: the NED velocity is
    /// the path-frame vector rotated by gamma_p (no trigonometry but atan2).
    pub fn from_path_frame_with(
        theta_x_m_s: f64,
        theta_y_m_s: f64,
        gamma_p_rad: f64,
        tangent_ned: VectorNed,
    ) -> Self {
        let (c, s) = (tangent_ned.x, tangent_ned.y);
        Self {
            speed_m_s: fast_hypot(theta_x_m_s, theta_y_m_s),
            direction_rad: wrap_to_pi(gamma_p_rad + theta_y_m_s.atan2(theta_x_m_s)),
            velocity_ned_m_s: VectorNed::new(
                theta_x_m_s * c - theta_y_m_s * s,
                theta_x_m_s * s + theta_y_m_s * c,
            ),
        }
    }

    /// The path-frame components (theta_x, theta_y) of this current for a
    /// segment of angle `gamma_p_rad`, m/s ([`in_path_frame`]).
    pub fn in_path_frame(&self, gamma_p_rad: f64) -> (f64, f64) {
        in_path_frame(self.speed_m_s, self.direction_rad, gamma_p_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NED -> path frame -> NED is the identity, in every quadrant.
    #[test]
    fn path_frame_round_trip() {
        for &(speed, dir, gamma) in &[(1.0, -0.7, 1.28), (2.5, 3.0, -2.0), (0.3, 1.5, 0.0)] {
            let (tx, ty) = in_path_frame(speed, dir, gamma);
            let c = CurrentEstimate::from_path_frame(tx, ty, gamma);
            assert!((c.speed_m_s - speed).abs() < 1e-12);
            assert!(wrap_to_pi(c.direction_rad - dir).abs() < 1e-12);
            let w = CurrentEstimate::from_path_frame_with(tx, ty, gamma, unit_ned(gamma));
            assert!((w.velocity_ned_m_s - c.velocity_ned_m_s).norm() < 1e-12);
        }
    }
}
