//! Tuning of the adaptive LOS law, validated in one place.

use nalgebra::Matrix2;

use super::trust::{EndOfPath, FollowTolerances};
use crate::error::{check, GuidanceError};
use crate::laws::following::FollowingParams;

/// Parameters of the adaptive LOS guidance law (Lekkas & Fossen 2014).
///
/// The defaults are the paper's Section VI values; the design constants the
/// paper leaves open (`theta_y_bound_m_s`, `alpha_sat`, `s_max`, `epsilon_m_s`)
/// default to values that are never active in that scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct AdaptiveLosParams {
    /// Lookahead distance Delta of eq. (15), metres.
    pub lookahead_m: f64,
    /// Speed Ut of the virtual particle along the path, eqs. (6)-(7), m/s.
    pub virtual_speed_m_s: f64,
    /// Along-track error gain kx of eq. (37), 1/s.
    pub kx: f64,
    /// Cross-track observer injection gain k1 of eq. (17), 1/s.
    pub k1: f64,
    /// Cross-track adaptation gain k2 of eq. (18), 1/s^2.
    pub k2: f64,
    /// Along-track observer injection gain k3 of eq. (39), 1/s.
    pub k3: f64,
    /// Along-track adaptation gain k4 of eq. (40), 1/s^2.
    pub k4: f64,
    /// Projection bound M_theta on |theta_y_hat| of eq. (18), m/s. Must
    /// exceed the largest cross-path current expected and stay below Ur.
    pub theta_y_bound_m_s: f64,
    /// Saturation limit v_max of eq. (27) on alpha_y / Delta (dimensionless).
    pub alpha_sat: f64,
    /// Bound on |s| = |theta_y_hat / (Ur + sigma)| in eq. (26), in (0, 1), so the
    /// square root stays real.
    pub s_max: f64,
    /// sigma of eq. (28), m/s: added to Ur when Ur < epsilon so eq. (26) stays finite.
    pub epsilon_m_s: f64,
    /// Optional lower limit on the surge reference u_rd, m/s.
    pub u_rd_min_m_s: Option<f64>,
    /// Optional upper limit on the surge reference u_rd, m/s.
    pub u_rd_max_m_s: Option<f64>,
    /// Largest |ur| or |vr| accepted, m/s. Faster readings are sensor faults;
    /// the bound also bounds the observer's stiffness Ur / Delta.
    pub max_relative_speed_m_s: f64,
    /// Longest time step accepted by one call, s. Longer gaps mean the inputs
    /// are stale and the caller must reset instead of integrating across them.
    pub max_step_s: f64,
    /// What the particle does past the last waypoint (beyond the paper,
    /// which goes on: [`EndOfPath::Continue`]).
    pub end_of_path: EndOfPath,
    /// Time constant of the follow check and of the uncertainty envelope,
    /// s (docs/EQUATIONS.md, section 10.1).
    pub follow_window_s: f64,
    /// u_rd - ur, low-passed over `follow_window_s`: above half of this
    /// holds theta_x_hat, above all of it the hull is slow and the particle
    /// waits for it, m/s.
    pub follow_surge_tol_m_s: f64,
    /// A heading this far off psi_d holds theta_y_hat for the step, rad.
    pub follow_heading_tol_rad: f64,
    /// The current estimate is converged below this uncertainty, m/s.
    pub converged_tol_m_s: f64,
}

impl Default for AdaptiveLosParams {
    fn default() -> Self {
        let f = FollowingParams::default();
        Self {
            lookahead_m: f.lookahead_m,
            virtual_speed_m_s: f.virtual_speed_m_s,
            kx: 0.5,
            k1: 10.0,
            k2: 0.8,
            k3: 10.0,
            k4: 1.0,
            theta_y_bound_m_s: 2.5,
            alpha_sat: 1.0,
            s_max: 0.99,
            epsilon_m_s: 1e-3,
            u_rd_min_m_s: None,
            u_rd_max_m_s: None,
            max_relative_speed_m_s: f.max_relative_speed_m_s,
            max_step_s: f.max_step_s,
            end_of_path: EndOfPath::Continue,
            follow_window_s: 5.0,
            follow_surge_tol_m_s: 0.3,
            follow_heading_tol_rad: 20f64.to_radians(),
            converged_tol_m_s: 0.05,
        }
    }
}

impl AdaptiveLosParams {
    /// The lookahead, particle speed and input limits, which the
    /// path-following laws share (and take from here to run on equal
    /// terms).
    pub fn following(&self) -> FollowingParams {
        FollowingParams {
            lookahead_m: self.lookahead_m,
            virtual_speed_m_s: self.virtual_speed_m_s,
            max_relative_speed_m_s: self.max_relative_speed_m_s,
            max_step_s: self.max_step_s,
        }
    }

    pub(crate) fn follow_tolerances(&self) -> FollowTolerances {
        FollowTolerances {
            window_s: self.follow_window_s,
            surge_m_s: self.follow_surge_tol_m_s,
            heading_rad: self.follow_heading_tol_rad,
        }
    }

    /// Checks every field and the Hurwitz condition (41).
    ///
    /// # Errors
    /// The first invalid field, with the range it must lie in.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        self.following().validate()?;
        check(
            "kx",
            self.kx,
            self.kx > 0.0,
            "must be > 0 for xe to converge (eq. 38)",
        )?;
        check("k1", self.k1, self.k1 >= 0.0, "must be >= 0")?;
        check("k2", self.k2, self.k2 > 0.0, "must be > 0")?;
        check("k3", self.k3, true, "must be finite")?;
        check("k4", self.k4, true, "must be finite")?;
        check(
            "theta_y_bound_m_s",
            self.theta_y_bound_m_s,
            self.theta_y_bound_m_s > 0.0,
            "must be > 0",
        )?;
        check(
            "alpha_sat",
            self.alpha_sat,
            self.alpha_sat > 0.0,
            "must be > 0",
        )?;
        check(
            "s_max",
            self.s_max,
            self.s_max > 0.0 && self.s_max < 1.0,
            "must lie in (0, 1)",
        )?;
        check(
            "epsilon_m_s",
            self.epsilon_m_s,
            self.epsilon_m_s > 0.0,
            "must be > 0",
        )?;
        for (name, value) in [
            ("follow_window_s", self.follow_window_s),
            ("follow_surge_tol_m_s", self.follow_surge_tol_m_s),
            ("follow_heading_tol_rad", self.follow_heading_tol_rad),
            ("converged_tol_m_s", self.converged_tol_m_s),
        ] {
            check(name, value, value > 0.0, "must be > 0")?;
        }
        if let Some(u) = self.u_rd_min_m_s {
            check("u_rd_min_m_s", u, u >= 0.0, "must be >= 0")?;
        }
        if let Some(u) = self.u_rd_max_m_s {
            check("u_rd_max_m_s", u, u > 0.0, "must be > 0")?;
            if let Some(lo) = self.u_rd_min_m_s {
                check("u_rd_max_m_s", u, u >= lo, "must be >= u_rd_min_m_s")?;
            }
        }
        // The observers are integrated by RK4 in sub-steps of h with
        // h * rate <= 0.2 (math::substeps), at most MAX_SUBSTEPS per call;
        // the fastest rate over a call of max_step_s must fit in them, or
        // h * rate grows past RK4's stability limit (2.8) and the state
        // overflows. The rate bound is k1 + max_relative_speed / Delta
        // (eq. (17)) or the along-track and adaptation rates.
        let fastest =
            (self.k1 + self.max_relative_speed_m_s / self.lookahead_m).max(rate_floor_per_s(self));
        let limit = MAX_OBSERVER_RATE_TIMES_STEP / self.max_step_s;
        // (NaN-safe: a NaN rate fails too.)
        if fastest.is_nan() || fastest > limit {
            return Err(GuidanceError::TooStiff {
                rate_per_s: fastest,
                limit_per_s: limit,
                max_step_s: self.max_step_s,
            });
        }
        if !along_track_is_hurwitz(self.kx, self.k3, self.k4) {
            return Err(GuidanceError::NotHurwitz {
                kx_plus_k3: self.kx + self.k3,
                k4: self.k4,
            });
        }
        Ok(())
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

/// The largest (fastest observer rate) x (max_step_s) the integrator
/// covers: 0.2 per RK4 sub-step times [`crate::math::MAX_SUBSTEPS`]
/// sub-steps (20 000; Section VI uses 10.6 1/s x 5 s = 53).
pub const MAX_OBSERVER_RATE_TIMES_STEP: f64 = 0.2 * crate::math::MAX_SUBSTEPS as f64;

/// Eq. (41): the along-track observer error matrix
/// A = [[-(kx + k3), 1], [-k4, 0]] must be Hurwitz.
///
/// For a 2x2 matrix that holds exactly when trace < 0 and det > 0.
pub fn along_track_is_hurwitz(kx: f64, k3: f64, k4: f64) -> bool {
    let a = Matrix2::new(-(kx + k3), 1.0, -k4, 0.0);
    a.trace() < 0.0 && a.determinant() > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_section_vi_and_valid() {
        let p = AdaptiveLosParams::default();
        assert_eq!(
            (
                p.lookahead_m,
                p.virtual_speed_m_s,
                p.kx,
                p.k1,
                p.k2,
                p.k3,
                p.k4
            ),
            (50.0, 5.0, 0.5, 10.0, 0.8, 10.0, 1.0)
        );
        // The paper's law: no surge limit, on past the last waypoint.
        assert_eq!((p.u_rd_min_m_s, p.u_rd_max_m_s), (None, None));
        assert_eq!(p.end_of_path, EndOfPath::Continue);
        p.validate().unwrap();
    }

    #[test]
    fn hurwitz_check_matches_eigenvalues() {
        // Cross-check the trace/determinant test against nalgebra's eigenvalues.
        for &(kx, k3, k4) in &[
            (0.5, 10.0, 1.0),
            (0.5, -0.6, 1.0),
            (0.5, 10.0, -0.1),
            (0.5, -0.5, 1.0),
            (0.1, 0.0, 4.0),
        ] {
            let a = Matrix2::new(-(kx + k3), 1.0, -k4, 0.0);
            let stable = a.complex_eigenvalues().iter().all(|l| l.re < 0.0);
            assert_eq!(along_track_is_hurwitz(kx, k3, k4), stable, "{kx} {k3} {k4}");
        }
    }

    /// Gains the integrator cannot follow are refused (issue 13: 1e308
    /// for a gain, a lookahead of 1e-300), and the bound's edge passes.
    #[test]
    fn refuses_gains_too_fast_for_the_integrator() {
        for f in [
            (|p: &mut AdaptiveLosParams| p.k1 = 1e308) as fn(&mut AdaptiveLosParams),
            |p| p.k3 = 1e308,
            |p| p.k2 = 1e308,
            |p| p.k4 = 1e308,
            |p| p.lookahead_m = 1e-300,
        ] {
            let mut p = AdaptiveLosParams::default();
            f(&mut p);
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains("fastest observer rate"), "{e}");
        }
        let mut edge = AdaptiveLosParams::default();
        edge.k1 = MAX_OBSERVER_RATE_TIMES_STEP / edge.max_step_s
            - edge.max_relative_speed_m_s / edge.lookahead_m;
        edge.validate().unwrap();
    }

    #[test]
    fn rejects_bad_gains_and_values() {
        let bad = |f: fn(&mut AdaptiveLosParams)| {
            let mut p = AdaptiveLosParams::default();
            f(&mut p);
            p.validate().unwrap_err()
        };
        assert!(matches!(
            bad(|p| p.k4 = -1.0),
            GuidanceError::NotHurwitz { .. }
        ));
        assert!(matches!(
            bad(|p| p.k3 = -0.6),
            GuidanceError::NotHurwitz { .. }
        ));
        assert!(matches!(
            bad(|p| p.lookahead_m = -1.0),
            GuidanceError::InvalidParameter {
                name: "lookahead_m",
                ..
            }
        ));
        assert!(matches!(
            bad(|p| p.virtual_speed_m_s = f64::NAN),
            GuidanceError::InvalidParameter {
                name: "virtual_speed_m_s",
                ..
            }
        ));
        assert!(matches!(
            bad(|p| p.theta_y_bound_m_s = 0.0),
            GuidanceError::InvalidParameter {
                name: "theta_y_bound_m_s",
                ..
            }
        ));
        assert!(matches!(
            bad(|p| p.s_max = 1.0),
            GuidanceError::InvalidParameter { name: "s_max", .. }
        ));
        assert!(matches!(
            bad(|p| {
                p.u_rd_min_m_s = Some(3.0);
                p.u_rd_max_m_s = Some(2.0);
            }),
            GuidanceError::InvalidParameter {
                name: "u_rd_max_m_s",
                ..
            }
        ));
    }
}
