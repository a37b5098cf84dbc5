//! Kinematic vessel of eqs. (1)-(3) of docs/EQUATIONS.md in a constant NED
//! current, for tests and the simulators. Two ways of following the
//! references: `Ideal` (Remark 1, perfect tracking), `Autopilot`
//! (first/second-order lags with limits, [`autopilot`]) and `Hull` (a
//! 3-DOF hull with thrusters and its own autopilot, [`hull`]).

pub mod autopilot;
pub mod hull;

pub use autopilot::AutopilotParams;
pub use hull::{HullAutopilotParams, HullError, HullParams, HullSim};

use crate::angle::wrap_to_pi;
use crate::frames::{PointNed, VectorNed};
use crate::interface::Measurement;

/// Kinematic state of the vessel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesselState {
    /// Position (x North, y East), metres.
    pub position_ned: PointNed,
    /// Heading psi, radians, in (-pi, pi].
    pub heading_rad: f64,
    /// Yaw rate r, rad/s.
    pub yaw_rate_rad_s: f64,
    /// Relative surge speed ur, m/s.
    pub ur_m_s: f64,
    /// Relative sway speed vr, m/s (zero in the ideal and autopilot modes:
    /// only the hull has sway dynamics).
    pub vr_m_s: f64,
}

impl VesselState {
    /// Ground velocity in NED, eqs. (1)-(2), for a current `current_ned_m_s`.
    pub fn ground_velocity_ned(&self, current_ned_m_s: VectorNed) -> VectorNed {
        let (s, c) = self.heading_rad.sin_cos();
        VectorNed::new(
            self.ur_m_s * c - self.vr_m_s * s,
            self.ur_m_s * s + self.vr_m_s * c,
        ) + current_ned_m_s
    }

    /// What a perfect navigation system reports.
    pub fn measurement(&self) -> Measurement {
        Measurement {
            position_ned: self.position_ned,
            heading_rad: self.heading_rad,
            ur_m_s: self.ur_m_s,
            vr_m_s: self.vr_m_s,
        }
    }
}

/// How the vessel follows the references.
#[derive(Debug, Clone, PartialEq)]
pub enum VesselMode {
    /// Remark 1: psi = psi_d, ur = u_rd, vr = 0 at every instant.
    Ideal,
    /// Heading and surge follow the references through [`AutopilotParams`].
    Autopilot(AutopilotParams),
    /// A 3-DOF hull and its autopilot; boxed, as it carries its model and
    /// thrust and controller states.
    Hull(Box<HullSim>),
}

/// The vessel: state, the constant current it sits in, and its mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Vessel {
    /// Present state.
    pub state: VesselState,
    /// Constant current (Vx North, Vy East), m/s.
    pub current_ned_m_s: VectorNed,
    /// How references are followed.
    pub mode: VesselMode,
}

impl Vessel {
    /// Delivered thrust of each thruster, N, padded with zeros; `None`
    /// for the kinematic modes, which have no thrusters.
    pub fn thrust_n(&self) -> Option<[f64; hull::MAX_THRUSTERS]> {
        match &self.mode {
            VesselMode::Hull(sim) => {
                let mut t = [0.0; hull::MAX_THRUSTERS];
                t[..sim.thrust_n().len()].copy_from_slice(sim.thrust_n());
                Some(t)
            }
            VesselMode::Ideal | VesselMode::Autopilot(_) => None,
        }
    }

    /// Moves the vessel over `dt_s` with the references held constant.
    pub fn advance(&mut self, psi_d_rad: f64, u_rd_m_s: f64, dt_s: f64) {
        match &mut self.mode {
            VesselMode::Ideal => {
                let s = &mut self.state;
                s.heading_rad = wrap_to_pi(psi_d_rad);
                s.ur_m_s = u_rd_m_s;
                s.vr_m_s = 0.0;
                s.yaw_rate_rad_s = 0.0;
                // Constant velocity over the interval: exact.
                s.position_ned += dt_s * s.ground_velocity_ned(self.current_ned_m_s);
            }
            VesselMode::Autopilot(ap) => autopilot::advance(
                &mut self.state,
                self.current_ned_m_s,
                ap,
                psi_d_rad,
                u_rd_m_s,
                dt_s,
            ),
            VesselMode::Hull(sim) => sim.advance(
                &mut self.state,
                self.current_ned_m_s,
                psi_d_rad,
                u_rd_m_s,
                dt_s,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vessel(mode: VesselMode) -> Vessel {
        Vessel {
            state: VesselState {
                position_ned: PointNed::origin(),
                heading_rad: 0.0,
                yaw_rate_rad_s: 0.0,
                ur_m_s: 2.0,
                vr_m_s: 0.0,
            },
            current_ned_m_s: VectorNed::new(0.0, 1.0),
            mode,
        }
    }

    #[test]
    fn ideal_moves_with_water_plus_current() {
        let mut v = vessel(VesselMode::Ideal);
        v.advance(std::f64::consts::FRAC_PI_2, 3.0, 2.0);
        // 3 m/s East through the water plus 1 m/s East current, for 2 s.
        assert!((v.state.position_ned - PointNed::new(0.0, 8.0)).norm() < 1e-12);
    }

    #[test]
    fn autopilot_settles_on_references_within_limits() {
        let ap = AutopilotParams::default();
        let mut v = vessel(VesselMode::Autopilot(ap));
        let mut max_r: f64 = 0.0;
        for _ in 0..600 {
            v.advance(1.0, 4.0, 0.05);
            max_r = max_r.max(v.state.yaw_rate_rad_s.abs());
        }
        assert!((v.state.heading_rad - 1.0).abs() < 1e-4);
        assert!((v.state.ur_m_s - 4.0).abs() < 1e-4);
        assert!(max_r <= ap.yaw_rate_max_rad_s + 1e-12);
        // First-order lag from 2 to 4 m/s would need 1 m/s^2 at start; limited to 0.5.
        let mut w = vessel(VesselMode::Autopilot(ap));
        w.advance(0.0, 4.0, 1.0);
        assert!((w.state.ur_m_s - 2.5).abs() < 1e-3);
    }
}
