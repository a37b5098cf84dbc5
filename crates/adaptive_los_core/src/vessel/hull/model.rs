//! The 3-DOF maneuvering model in relative-velocity form for a constant
//! irrotational current (Fossen 2021, the maneuvering model with ocean
//! currents; docs/HULL.md):
//!
//! ```text
//! eta'  = R(psi) nu_r + [Vx, Vy, 0]^T                         (H1)  NED
//! M nu_r' + C_RB(nu_r) nu_r + C_A(nu_r) nu_r + D(nu_r) nu_r = tau   (H2)  body
//! f_i'  = (sat_i(f_cmd_i) - f_i) / T_i                        (H3)  thrusters
//! ```
//!
//! with nu_r = (ur, vr, r) through the water and M = M_RB + M_A. For a
//! planar body the Coriolis-centripetal force of any symmetric M is
//! C(nu) nu = (-r p_y, r p_x, u p_y - v p_x) with p = M nu (the skew-symmetric
//! parametrisation of Fossen 2021 for C_RB and C_A); it is linear in M,
//! so C_RB + C_A = C(M_RB + M_A), and nu^T C(nu) nu = 0. With the current
//! constant in NED, M_RB nu' + C_RB(nu) nu = M_RB nu_r' + C_RB(nu_r) nu_r
//! (the current's body components rotate at -r and the terms cancel), so
//! (H2) is exact in nu_r.

use nalgebra::{Matrix3, SVector, Vector3};

use crate::angle::wrap_to_pi;
use crate::frames::{PointNed, VectorNed};
use crate::math::rk4;

use super::params::{HullError, HullParams, MAX_THRUSTERS};

/// Strips of the cross-flow integral over -L/2..L/2 (midpoint rule).
const CROSS_FLOW_STRIPS: usize = 20;

/// Plant state vector: x, y, psi, ur, vr, r, then the thrusts.
pub(crate) type PlantVector = SVector<f64, { 6 + MAX_THRUSTERS }>;

/// A validated hull with its mass matrices, ready to integrate.
#[derive(Debug, Clone, PartialEq)]
pub struct HullModel {
    params: HullParams,
    m_rb: Matrix3<f64>,
    m_a: Matrix3<f64>,
    m_inv: Matrix3<f64>,
}

/// The hull's state: pose in NED, velocity through the water in body axes,
/// delivered thrusts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullState {
    /// Position (x North, y East), m.
    pub position_ned: PointNed,
    /// Heading psi, rad, in (-pi, pi].
    pub heading_rad: f64,
    /// nu_r = (ur, vr, r): surge and sway through the water (m/s, body x
    /// forward, y starboard) and yaw rate (rad/s).
    pub nu_r: Vector3<f64>,
    /// Delivered thrust of each thruster, N (unused slots 0).
    pub thrust_n: [f64; MAX_THRUSTERS],
}

impl HullState {
    pub(crate) fn to_vector(self) -> PlantVector {
        let mut x = PlantVector::zeros();
        x[0] = self.position_ned.x;
        x[1] = self.position_ned.y;
        x[2] = self.heading_rad;
        x.fixed_rows_mut::<3>(3).copy_from(&self.nu_r);
        for (i, f) in self.thrust_n.iter().enumerate() {
            x[6 + i] = *f;
        }
        x
    }

    pub(crate) fn from_vector(x: &PlantVector) -> Self {
        let mut thrust_n = [0.0; MAX_THRUSTERS];
        for (i, f) in thrust_n.iter_mut().enumerate() {
            *f = x[6 + i];
        }
        Self {
            position_ned: PointNed::new(x[0], x[1]),
            heading_rad: wrap_to_pi(x[2]),
            nu_r: x.fixed_rows::<3>(3).into_owned(),
            thrust_n,
        }
    }
}

/// Longest internal RK4 step of the hull, s. The fastest modes of the Otter
/// are the thruster lag (1 / 0.1 s = 10 1/s) and the square-law yaw damping
/// at the yaw-rate limit (2 * 432 * 0.3 / 43.2 = 6 1/s); h = 0.01 s keeps
/// h * lambda <= 0.1, far inside RK4's stability region (2.8), with a local
/// error of order (h lambda)^5 / 120 = 1e-7 per step away from the clamps
/// (thrust limits, anti-windup) where the right-hand side has kinks. The
/// step-size test in `tests/hull_physics.rs` checks it: halving h moves a
/// 60 s closed-loop run with two turns (about 120 m) by 0.08 mm.
pub const HULL_STEP_S: f64 = 0.01;

impl HullModel {
    /// # Errors
    /// See [`HullParams::validate`].
    pub fn new(params: HullParams) -> Result<Self, HullError> {
        params.validate()?;
        let m = params.mass_kg;
        let [xg, yg] = params.cg_m;
        let iz = params.inertia_z_co_kg_m2();
        // Fossen 2021, M_RB about CO reduced to surge, sway, yaw.
        let m_rb = Matrix3::new(m, 0.0, -m * yg, 0.0, m, m * xg, -m * yg, m * xg, iz);
        let a = &params.added_mass;
        let m_a =
            Matrix3::from_diagonal(&Vector3::new(-a.x_udot_kg, -a.y_vdot_kg, -a.n_rdot_kg_m2));
        // M_RB is positive definite (m > 0, I_g > 0) and M_A semi-definite.
        let m_inv = (m_rb + m_a)
            .try_inverse()
            .ok_or_else(|| HullError::InvalidField {
                field: "mass_kg".into(),
                value: m,
                reason: "mass matrix is singular",
            })?;
        Ok(Self {
            params,
            m_rb,
            m_a,
            m_inv,
        })
    }

    /// The hull description.
    pub fn params(&self) -> &HullParams {
        &self.params
    }

    /// M_RB, about CO.
    pub fn rigid_body_mass(&self) -> Matrix3<f64> {
        self.m_rb
    }

    /// M_A.
    pub fn added_mass(&self) -> Matrix3<f64> {
        self.m_a
    }

    /// M = M_RB + M_A.
    pub fn mass_matrix(&self) -> Matrix3<f64> {
        self.m_rb + self.m_a
    }

    /// Kinetic energy of hull and entrained water, 1/2 nu_r^T M nu_r, J.
    pub fn kinetic_energy_j(&self, nu_r: &Vector3<f64>) -> f64 {
        0.5 * nu_r.dot(&(self.mass_matrix() * nu_r))
    }

    /// (C_RB(nu) + C_A(nu)) nu = (-r p_y, r p_x, u p_y - v p_x), p = M nu.
    pub fn coriolis_force(&self, nu: &Vector3<f64>) -> Vector3<f64> {
        let p = self.mass_matrix() * nu;
        let (u, v, r) = (nu[0], nu[1], nu[2]);
        Vector3::new(-r * p[1], r * p[0], u * p[1] - v * p[0])
    }

    /// D(nu) nu, the dissipative force (opposes motion: nu^T D(nu) nu >= 0):
    /// linear, square-law and cross-flow drag.
    pub fn damping_force(&self, nu: &Vector3<f64>) -> Vector3<f64> {
        let (u, v, r) = (nu[0], nu[1], nu[2]);
        let l = &self.params.linear_damping;
        let q = &self.params.quadratic_damping;
        let mut d = Vector3::new(
            -l.x_u_kg_s * u - q.x_uu_kg_m * u.abs() * u,
            -l.y_v_kg_s * v - q.y_vv_kg_m * v.abs() * v,
            -l.n_r_kg_m2_s * r - q.n_rr_kg_m2 * r.abs() * r,
        );
        let cf = &self.params.cross_flow;
        let k = 0.5 * self.params.water_density_kg_m3 * cf.draft_m * cf.drag_coefficient;
        if k > 0.0 {
            let len = self.params.length_m;
            let dx = len / CROSS_FLOW_STRIPS as f64;
            let (mut y, mut n) = (0.0, 0.0);
            for i in 0..CROSS_FLOW_STRIPS {
                let x = -0.5 * len + (i as f64 + 0.5) * dx;
                let w = v + x * r;
                let f = k * w.abs() * w * dx;
                y += f;
                n += x * f;
            }
            d[1] += y;
            d[2] += n;
        }
        d
    }

    /// tau = sum of the thrusters' (X, Y, N), N and N m.
    pub fn thrust_force(&self, thrust_n: &[f64; MAX_THRUSTERS]) -> Vector3<f64> {
        self.params
            .thrusters
            .iter()
            .zip(thrust_n)
            .fold(Vector3::zeros(), |acc, (t, f)| {
                acc + Vector3::from(t.tau(*f))
            })
    }

    /// nu_r' from (H2).
    pub fn acceleration(&self, nu_r: &Vector3<f64>, tau: &Vector3<f64>) -> Vector3<f64> {
        self.m_inv * (tau - self.coriolis_force(nu_r) - self.damping_force(nu_r))
    }

    /// Rates of the plant vector (H1)-(H3) with commanded thrusts `cmd_n`.
    pub(crate) fn plant_rates(
        &self,
        x: &PlantVector,
        cmd_n: &[f64; MAX_THRUSTERS],
        current_ned_m_s: VectorNed,
    ) -> PlantVector {
        let nu: Vector3<f64> = x.fixed_rows::<3>(3).into_owned();
        let mut thrust = [0.0; MAX_THRUSTERS];
        for (i, f) in thrust.iter_mut().enumerate() {
            *f = x[6 + i];
        }
        let nu_dot = self.acceleration(&nu, &self.thrust_force(&thrust));
        let (s, c) = x[2].sin_cos();
        let mut dx = PlantVector::zeros();
        dx[0] = nu[0] * c - nu[1] * s + current_ned_m_s.x;
        dx[1] = nu[0] * s + nu[1] * c + current_ned_m_s.y;
        dx[2] = nu[2];
        dx.fixed_rows_mut::<3>(3).copy_from(&nu_dot);
        for (i, t) in self.params.thrusters.iter().enumerate() {
            dx[6 + i] = (t.saturate(cmd_n[i]) - thrust[i]) / t.time_constant_s;
        }
        dx
    }

    /// Moves `st` over `dt_s` with the thrust commands `cmd_n` held, by RK4
    /// in equal sub-steps of at most `max_step_s` (use [`HULL_STEP_S`]).
    pub fn advance_open_loop(
        &self,
        st: &mut HullState,
        cmd_n: &[f64; MAX_THRUSTERS],
        current_ned_m_s: VectorNed,
        dt_s: f64,
        max_step_s: f64,
    ) {
        let n = (dt_s / max_step_s).ceil().max(1.0) as usize;
        let x = rk4(
            st.to_vector(),
            dt_s / n as f64,
            n,
            |x| self.plant_rates(x, cmd_n, current_ned_m_s),
            |x| x,
        );
        *st = HullState::from_vector(&x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vessel::hull::otter::otter;

    #[test]
    fn coriolis_does_no_work_and_damping_dissipates() {
        let m = HullModel::new(otter()).unwrap();
        for nu in [
            Vector3::new(2.0, -0.3, 0.4),
            Vector3::new(-1.0, 0.5, -0.2),
            Vector3::new(0.1, 1.0, 1.0),
        ] {
            assert!(nu.dot(&m.coriolis_force(&nu)).abs() < 1e-12);
            assert!(nu.dot(&m.damping_force(&nu)) > 0.0);
        }
        // Mass matrix symmetric positive definite.
        let mm = m.mass_matrix();
        assert_eq!(mm, mm.transpose());
        assert!(mm.symmetric_eigenvalues().iter().all(|e| *e > 0.0));
    }

    #[test]
    fn starboard_propeller_pushes_the_bow_to_port() {
        let m = HullModel::new(otter()).unwrap();
        let tau = m.thrust_force(&[0.0, 100.0, 0.0, 0.0]);
        assert!((tau - Vector3::new(100.0, 0.0, -39.5)).norm() < 1e-12);
    }
}
