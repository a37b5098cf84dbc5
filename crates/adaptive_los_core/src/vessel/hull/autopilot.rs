//! Heading and surge-speed autopilot of a hull, as on the boat: it takes
//! psi_d and u_rd as the guidance law publishes them and commands the
//! thrusters.
//!
//! - Both loops cancel the measured Coriolis force (C_RB + C_A)(nu_r) nu_r
//!   of their axis (the Munk moment in yaw).
//! - Heading: a critically damped second-order reference model
//!   psi_ref'' = w_ref^2 wrap(psi_d - psi_ref) - 2 w_ref r_ref, with |r_ref|
//!   limited to the yaw-rate limit (written as r_ref' = 2 w_ref (sat((w_ref / 2)
//!   wrap(psi_d - psi_ref)) - r_ref), continuous), followed by PID with acceleration and
//!   damping feed-forward (the PID heading autopilot with reference model of
//!   Fossen 2021, the chapter on motion control):
//!   N = M_33 (r_ref' - 2 zeta w e_r - w^2 e - w^3/10 z) + d_N(r_ref),
//!   e = wrap(psi - psi_ref), e_r = r - r_ref, z' = e.
//! - Surge: u_ref follows u_rd clamped to [surge_min, surge_max] by a
//!   first-order lag with an acceleration limit; PI with feed-forward:
//!   X = M_11 (u_ref' - 2 w_u e_u - w_u^2 z_u) + d_X(u_ref), e_u = u - u_ref.
//! - Allocation of (X, N) to the thrusters by the pseudo-inverse of the
//!   thrust configuration, yaw first: the yaw share is scaled down until
//!   it fits the bollard limits, then the surge share until it fits too. Anti-windup: an integrator stops while its
//!   demand is cut and its error would grow the demand.

use nalgebra::{Matrix2, SVector, Vector3};

use crate::angle::wrap_to_pi;

use super::model::HullModel;
use super::params::{field_check, HullError, MAX_THRUSTERS};

/// Tuning of the hull autopilot. The defaults suit the Otter (yaw time
/// constant 1 s, top speed 3.09 m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct HullAutopilotParams {
    /// Natural frequency w_ref of the heading reference model, rad/s.
    pub heading_ref_natural_freq_rad_s: f64,
    /// Limit on |r_ref|, rad/s: the turn rate the guidance may ask for.
    pub yaw_rate_max_rad_s: f64,
    /// Natural frequency w of the heading PID loop, rad/s.
    pub heading_natural_freq_rad_s: f64,
    /// Damping ratio zeta of the heading PID loop.
    pub heading_damping: f64,
    /// Time constant of the surge reference lag, s.
    pub surge_time_constant_s: f64,
    /// Limit on |u_ref'|, m/s^2.
    pub surge_accel_max_m_s2: f64,
    /// Natural frequency w_u of the (critically damped) surge PI loop, rad/s.
    pub surge_natural_freq_rad_s: f64,
    /// Lowest surge reference followed, m/s.
    pub surge_min_m_s: f64,
    /// Highest surge reference followed, m/s (inside the hull's top speed,
    /// so thrust is left for steering).
    pub surge_max_m_s: f64,
}

impl Default for HullAutopilotParams {
    fn default() -> Self {
        Self {
            heading_ref_natural_freq_rad_s: 1.0,
            yaw_rate_max_rad_s: 15f64.to_radians(),
            heading_natural_freq_rad_s: 2.0,
            heading_damping: 1.0,
            surge_time_constant_s: 1.0,
            surge_accel_max_m_s2: 0.3,
            surge_natural_freq_rad_s: 1.0,
            surge_min_m_s: 0.0,
            surge_max_m_s: 2.5,
        }
    }
}

impl HullAutopilotParams {
    /// # Errors
    /// A non-finite or non-positive gain or limit, or surge limits out of order.
    pub fn validate(&self) -> Result<(), HullError> {
        for (f, v) in [
            (
                "autopilot.heading_ref_natural_freq_rad_s",
                self.heading_ref_natural_freq_rad_s,
            ),
            ("autopilot.yaw_rate_max_rad_s", self.yaw_rate_max_rad_s),
            (
                "autopilot.heading_natural_freq_rad_s",
                self.heading_natural_freq_rad_s,
            ),
            ("autopilot.heading_damping", self.heading_damping),
            (
                "autopilot.surge_time_constant_s",
                self.surge_time_constant_s,
            ),
            ("autopilot.surge_accel_max_m_s2", self.surge_accel_max_m_s2),
            (
                "autopilot.surge_natural_freq_rad_s",
                self.surge_natural_freq_rad_s,
            ),
        ] {
            field_check(f, v, v > 0.0, "must be > 0")?;
        }
        field_check(
            "autopilot.surge_min_m_s",
            self.surge_min_m_s,
            true,
            "must be finite",
        )?;
        field_check(
            "autopilot.surge_max_m_s",
            self.surge_max_m_s,
            self.surge_max_m_s > self.surge_min_m_s,
            "must be > surge_min_m_s",
        )
    }
}

/// Controller state vector: psi_ref, r_ref, z (heading integral, rad s),
/// u_ref, z_u (surge integral, m).
pub(crate) type ControllerVector = SVector<f64, 5>;

/// The pseudo-inverse allocation of (X, N) for a hull's thrusters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Allocation {
    /// Thrust per unit X (column 0) and per unit N (column 1), per thruster.
    per_unit: [[f64; 2]; MAX_THRUSTERS],
    /// Bollard limits (-astern, forward) per thruster; (0, 0) when unused.
    limits: [(f64, f64); MAX_THRUSTERS],
}

impl Allocation {
    /// # Errors
    /// [`HullError::NotSteerable`] when B B^T is singular.
    pub(crate) fn new(model: &HullModel) -> Result<Self, HullError> {
        let ts = &model.params().thrusters;
        let mut bbt = Matrix2::zeros();
        for t in ts {
            let [x, _, n] = t.tau(1.0);
            let b = nalgebra::Vector2::new(x, n);
            bbt += b * b.transpose();
        }
        let scale = bbt.norm().max(f64::MIN_POSITIVE);
        let inv = match bbt.try_inverse() {
            Some(inv) if bbt.determinant().abs() > 1e-9 * scale * scale => inv,
            _ => return Err(HullError::NotSteerable),
        };
        let mut per_unit = [[0.0; 2]; MAX_THRUSTERS];
        let mut limits = [(0.0, 0.0); MAX_THRUSTERS];
        for (i, t) in ts.iter().enumerate() {
            let [x, _, n] = t.tau(1.0);
            let row = nalgebra::Vector2::new(x, n).transpose() * inv;
            per_unit[i] = [row[0], row[1]];
            limits[i] = (-t.max_astern_n, t.max_forward_n);
        }
        Ok(Self { per_unit, limits })
    }

    /// Thrusts for (X, N), yaw first; also whether the surge and the yaw
    /// demands were cut. The yaw share is scaled by the largest mu in
    /// [0, 1] that fits the limits, then the surge share by the largest
    /// lambda that still fits: both are continuous in (X, N), so RK4 keeps
    /// its accuracy across the switch.
    pub(crate) fn allocate(&self, x_n: f64, n_nm: f64) -> ([f64; MAX_THRUSTERS], bool, bool) {
        // Largest s in [0, 1] with base + s * delta inside [lo, hi], base inside.
        let fit = |base: f64, delta: f64, lo: f64, hi: f64| {
            if delta > 0.0 {
                ((hi - base) / delta).max(0.0)
            } else if delta < 0.0 {
                ((lo - base) / delta).max(0.0)
            } else {
                1.0
            }
        };
        let mut mu: f64 = 1.0;
        for (p, (lo, hi)) in self.per_unit.iter().zip(self.limits) {
            mu = mu.min(fit(0.0, p[1] * n_nm, lo, hi));
        }
        let mut lambda: f64 = 1.0;
        for (p, (lo, hi)) in self.per_unit.iter().zip(self.limits) {
            lambda = lambda.min(fit(mu * p[1] * n_nm, p[0] * x_n, lo, hi));
        }
        let mut f = [0.0; MAX_THRUSTERS];
        for (i, (p, (lo, hi))) in self.per_unit.iter().zip(self.limits).enumerate() {
            f[i] = (mu * p[1] * n_nm + lambda * p[0] * x_n).clamp(lo, hi);
        }
        (f, lambda < 1.0, mu < 1.0)
    }
}

/// Surge force that holds `u` steady against the hull's surge damping,
/// d_X(u) = -(X_u u + X_|u|u |u| u), N.
pub(crate) fn surge_feed_forward_n(model: &HullModel, u: f64) -> f64 {
    let p = model.params();
    -(p.linear_damping.x_u_kg_s * u + p.quadratic_damping.x_uu_kg_m * u.abs() * u)
}

/// Yaw moment that holds `r` steady against the hull's yaw damping,
/// d_N(r) = -(N_r r + N_|r|r |r| r), N m.
fn yaw_feed_forward_nm(model: &HullModel, r: f64) -> f64 {
    let p = model.params();
    -(p.linear_damping.n_r_kg_m2_s * r + p.quadratic_damping.n_rr_kg_m2 * r.abs() * r)
}

/// Thrust commands and controller rates at one instant, references
/// (psi_d, u_rd) held. `psi` is the hull's heading (rad), `nu_r` its
/// (ur, vr, r) through the water (m/s, m/s, rad/s).
pub(crate) fn control(
    model: &HullModel,
    alloc: &Allocation,
    ap: &HullAutopilotParams,
    c: &ControllerVector,
    psi: f64,
    nu_r: &Vector3<f64>,
    (psi_d, u_rd): (f64, f64),
) -> ([f64; MAX_THRUSTERS], ControllerVector) {
    let (u, r) = (nu_r[0], nu_r[2]);
    // Measured Coriolis force, cancelled in surge and yaw: its yaw part holds
    // the Munk moment (X_udot - Y_vdot) u v, which with little sway damping
    // would otherwise take most of the heading loop's stiffness at speed.
    let coriolis = model.coriolis_force(nu_r);
    let (psi_ref, r_ref, z, u_ref, z_u) = (c[0], c[1], c[2], c[3], c[4]);
    let m = model.mass_matrix();
    // Heading reference model, rate limited: r_ref relaxes at 2 w_ref toward
    // (w_ref / 2) wrap(psi_d - psi_ref) clamped to the limit. Unclamped this is
    // psi_ref'' = w_ref^2 wrap(psi_d - psi_ref) - 2 w_ref r_ref; clamped, it
    // keeps |r_ref| <= r_max and stays continuous.
    let w_ref = ap.heading_ref_natural_freq_rad_s;
    let r_max = ap.yaw_rate_max_rad_s;
    let r_target = (0.5 * w_ref * wrap_to_pi(psi_d - psi_ref)).clamp(-r_max, r_max);
    let a_ref = 2.0 * w_ref * (r_target - r_ref);
    let w = ap.heading_natural_freq_rad_s;
    let e = wrap_to_pi(psi - psi_ref);
    let e_r = r - r_ref;
    let n_nm = m[(2, 2)]
        * (a_ref - 2.0 * ap.heading_damping * w * e_r - w * w * e - 0.1 * w * w * w * z)
        + yaw_feed_forward_nm(model, r_ref)
        + coriolis[2];
    // Surge reference and PI.
    let u_c = u_rd.clamp(ap.surge_min_m_s, ap.surge_max_m_s);
    let u_ref_dot = ((u_c - u_ref) / ap.surge_time_constant_s)
        .clamp(-ap.surge_accel_max_m_s2, ap.surge_accel_max_m_s2);
    let w_u = ap.surge_natural_freq_rad_s;
    let e_u = u - u_ref;
    let x_n = m[(0, 0)] * (u_ref_dot - 2.0 * w_u * e_u - w_u * w_u * z_u)
        + surge_feed_forward_n(model, u_ref)
        + coriolis[0];
    let (cmd, surge_cut, yaw_cut) = alloc.allocate(x_n, n_nm);
    // Anti-windup: d(demand)/dt from the integral has the sign of -error.
    let z_dot = if yaw_cut && -e * n_nm > 0.0 { 0.0 } else { e };
    let z_u_dot = if surge_cut && -e_u * x_n > 0.0 {
        0.0
    } else {
        e_u
    };
    let rates = ControllerVector::new(r_ref, a_ref, z_dot, u_ref_dot, z_u_dot);
    (cmd, rates)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vessel::hull::otter::otter;

    #[test]
    fn allocation_is_exact_inside_the_limits_and_puts_yaw_first() {
        let m = HullModel::new(otter()).unwrap();
        let a = Allocation::new(&m).unwrap();
        let (f, surge_cut, yaw_cut) = a.allocate(100.0, 10.0);
        let tau = m.thrust_force(&f);
        assert!((tau[0] - 100.0).abs() < 1e-9 && (tau[2] - 10.0).abs() < 1e-9);
        assert!(!surge_cut && !yaw_cut);
        // Full ahead and a hard turn: the yaw moment is kept, surge gives way.
        let (f, surge_cut, yaw_cut) = a.allocate(300.0, -30.0);
        let tau = m.thrust_force(&f);
        assert!((tau[2] + 30.0).abs() < 1e-9, "{tau}");
        assert!(surge_cut && !yaw_cut && tau[0] < 300.0);
        assert!(f.iter().all(|t| *t <= 119.68 + 1e-12));
    }

    #[test]
    fn a_hull_with_one_centred_propeller_is_not_steerable() {
        let mut h = otter();
        h.thrusters.truncate(1);
        h.thrusters[0].position_m[1] = 0.0;
        let m = HullModel::new(h).unwrap();
        assert_eq!(Allocation::new(&m), Err(HullError::NotSteerable));
    }
}
