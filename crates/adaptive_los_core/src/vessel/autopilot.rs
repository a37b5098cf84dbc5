//! The autopilot vessel: heading and surge follow the references through a
//! second-order heading response and a first-order surge lag, both rate
//! limited. Kinematics of eqs. (1)-(3) of docs/EQUATIONS.md.

use nalgebra::Vector5;

use crate::angle::wrap_to_pi;
use crate::error::GuidanceError;
use crate::frames::{PointNed, VectorNed};
use crate::math::rk4;

use super::VesselState;

/// Closed-loop response of an autopilot to psi_d and u_rd. The defaults are a
/// ship of a few tens of metres: heading settles in about 10 s, yaw rate at
/// most 10 deg/s, surge time constant 2 s, acceleration at most 0.5 m/s^2.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct AutopilotParams {
    /// Natural frequency omega_n of psi'' = omega_n^2 (psi_d - psi) - 2 zeta omega_n r, rad/s.
    pub heading_natural_freq_rad_s: f64,
    /// Damping ratio zeta of the heading response.
    pub heading_damping: f64,
    /// Limit on |r|, rad/s.
    pub yaw_rate_max_rad_s: f64,
    /// Time constant T of ur' = (u_rd - ur) / T, s.
    pub surge_time_constant_s: f64,
    /// Limit on |ur'|, m/s^2.
    pub surge_accel_max_m_s2: f64,
}

impl Default for AutopilotParams {
    fn default() -> Self {
        Self {
            heading_natural_freq_rad_s: 0.5,
            heading_damping: 1.0,
            yaw_rate_max_rad_s: 10f64.to_radians(),
            surge_time_constant_s: 2.0,
            surge_accel_max_m_s2: 0.5,
        }
    }
}

impl AutopilotParams {
    /// # Errors
    /// A non-finite or non-positive field.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        for (name, value) in [
            (
                "heading_natural_freq_rad_s",
                self.heading_natural_freq_rad_s,
            ),
            ("heading_damping", self.heading_damping),
            ("yaw_rate_max_rad_s", self.yaw_rate_max_rad_s),
            ("surge_time_constant_s", self.surge_time_constant_s),
            ("surge_accel_max_m_s2", self.surge_accel_max_m_s2),
        ] {
            crate::error::check(name, value, value > 0.0, "must be > 0")?;
        }
        Ok(())
    }
}

/// Longest internal integration step of the autopilot model, s.
const MAX_SUBSTEP_S: f64 = 0.01;

/// Moves `st` over `dt_s` with the references held: RK4 on
/// (x, y, psi, r, ur), eqs. (1)-(3) plus the autopilot response, in
/// sub-steps of at most [`MAX_SUBSTEP_S`].
pub(crate) fn advance(
    st: &mut VesselState,
    current_ned_m_s: VectorNed,
    ap: &AutopilotParams,
    psi_d: f64,
    u_rd: f64,
    dt_s: f64,
) {
    let current = current_ned_m_s;
    let vr = st.vr_m_s;
    let wn = ap.heading_natural_freq_rad_s;
    let r_max = ap.yaw_rate_max_rad_s;
    let rates = |x: &Vector5<f64>| {
        let (psi, r, ur) = (x[2], x[3], x[4]);
        let (s, c) = psi.sin_cos();
        let mut r_dot = wn * wn * wrap_to_pi(psi_d - psi) - 2.0 * ap.heading_damping * wn * r;
        // Rate limit: no acceleration past the limit.
        if r.abs() >= r_max && r * r_dot > 0.0 {
            r_dot = 0.0;
        }
        let ur_dot = ((u_rd - ur) / ap.surge_time_constant_s)
            .clamp(-ap.surge_accel_max_m_s2, ap.surge_accel_max_m_s2);
        Vector5::new(
            ur * c - vr * s + current.x,
            ur * s + vr * c + current.y,
            r.clamp(-r_max, r_max),
            r_dot,
            ur_dot,
        )
    };
    let x0 = Vector5::new(
        st.position_ned.x,
        st.position_ned.y,
        st.heading_rad,
        st.yaw_rate_rad_s,
        st.ur_m_s,
    );
    let n = (dt_s / MAX_SUBSTEP_S).ceil().max(1.0) as usize;
    let x = rk4(x0, dt_s / n as f64, n, rates, |mut x| {
        x[3] = x[3].clamp(-r_max, r_max);
        x
    });
    st.position_ned = PointNed::new(x[0], x[1]);
    st.heading_rad = wrap_to_pi(x[2]);
    st.yaw_rate_rad_s = x[3];
    st.ur_m_s = x[4];
}
