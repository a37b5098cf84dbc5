//! Adaptive LOS guidance with crab-angle estimation of T. I. Fossen,
//! K. Y. Pettersen and R. Galeazzi, "Line-of-sight path following for Dubins
//! paths with adaptive sideslip compensation of drift forces", IEEE
//! Transactions on Control Systems Technology 23(2), 2015, pp. 820-827
//! (docs/EQUATIONS.md, "Comparison laws"):
//!
//! ```text
//! psi_d     = gamma_p - beta_hat - atan(ye / Delta)
//! beta_hat' = gamma Delta / sqrt(Delta^2 + ye^2) ye
//! ur_d      = Ut
//! ```
//!
//! beta_hat estimates the crab angle beta = course - heading that the
//! current (and any sway) imposes; once it has converged the course points
//! along the LOS vector and ye -> 0. As in Fossen's MSS implementation
//! (`ALOSpsi.m`) the estimate is kept inside |beta_hat| <= bound by
//! parameter projection.
//!
//! Gain choice: linearised about the line (vr = 0, ur = Ut, small crab
//! angle) the loop is ye'' + (Ut / Delta) ye' + gamma Ut ye = 0. The default
//! gamma = Ut / (2 Delta^2) = 1e-3 rad/(m s) at the Section VI values
//! (Ut = 5 m/s, Delta = 50 m) gives damping 1/sqrt(2) and natural frequency
//! Ut / (sqrt(2) Delta) = 0.071 rad/s, like the default ILOS gain.

use crate::angle::wrap_to_pi;
use crate::error::{check, GuidanceError};
use crate::interface::Measurement;
use crate::laws::following::{integrate_over, FollowingParams, HeadingLaw, PathFollowing, Tick};
use crate::math::project;

/// Default adaptation gain gamma, rad/(m s) (damping 1/sqrt(2) at Section VI).
pub const DEFAULT_GAMMA: f64 = 1e-3;

/// Default projection bound on |beta_hat|, radians (60 deg).
pub const DEFAULT_BETA_HAT_BOUND_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// Parameters of ALOS. Defaults: Delta = 50 m, Ut = 5 m/s (Section VI),
/// gamma = [`DEFAULT_GAMMA`], |beta_hat| <= [`DEFAULT_BETA_HAT_BOUND_RAD`],
/// the input limits of the paper's law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct AlosParams {
    /// Lookahead distance Delta, metres.
    pub lookahead_m: f64,
    /// Speed Ut of the virtual particle, m/s; also the constant surge
    /// reference ur_d.
    pub virtual_speed_m_s: f64,
    /// Adaptation gain gamma, rad/(m s) (> 0).
    pub gamma: f64,
    /// Projection bound on |beta_hat|, radians, in (0, pi/2).
    pub beta_hat_bound_rad: f64,
    /// Largest |ur| or |vr| accepted, m/s.
    pub max_relative_speed_m_s: f64,
    /// Longest time step accepted by one call, s.
    pub max_step_s: f64,
}

impl Default for AlosParams {
    fn default() -> Self {
        Self::matching(&FollowingParams::default())
    }
}

impl AlosParams {
    /// The common parameters `f`, default gamma and bound.
    pub fn matching(f: &FollowingParams) -> Self {
        Self {
            lookahead_m: f.lookahead_m,
            virtual_speed_m_s: f.virtual_speed_m_s,
            gamma: DEFAULT_GAMMA,
            beta_hat_bound_rad: DEFAULT_BETA_HAT_BOUND_RAD,
            max_relative_speed_m_s: f.max_relative_speed_m_s,
            max_step_s: f.max_step_s,
        }
    }

    /// The common parameters.
    pub fn following(&self) -> FollowingParams {
        FollowingParams {
            lookahead_m: self.lookahead_m,
            virtual_speed_m_s: self.virtual_speed_m_s,
            max_relative_speed_m_s: self.max_relative_speed_m_s,
            max_step_s: self.max_step_s,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// The first invalid field.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        self.following().validate()?;
        check("gamma", self.gamma, self.gamma > 0.0, "must be > 0")?;
        check(
            "beta_hat_bound_rad",
            self.beta_hat_bound_rad,
            self.beta_hat_bound_rad > 0.0 && self.beta_hat_bound_rad < std::f64::consts::FRAC_PI_2,
            "must lie in (0, pi/2)",
        )
    }
}

/// The ALOS heading law and its crab-angle estimate beta_hat (radians).
#[derive(Debug, Clone, Copy)]
pub enum AlosHeading {}

/// What ALOS adds to every output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlosDetail {
    /// Crab-angle estimate beta_hat of Fossen et al. (2015), radians.
    pub beta_hat_rad: f64,
}

impl HeadingLaw for AlosHeading {
    type Params = AlosParams;
    type State = f64;
    type Detail = AlosDetail;
    const NAME: &'static str = "alos";

    fn following(p: &AlosParams) -> FollowingParams {
        p.following()
    }

    fn validate(p: &AlosParams) -> Result<(), GuidanceError> {
        p.validate()
    }

    fn integrate(p: &AlosParams, beta_hat_rad: f64, tick: &Tick, dt_s: f64) -> f64 {
        let (delta, bound) = (p.lookahead_m, p.beta_hat_bound_rad);
        // The rate does not depend on beta_hat (except through the
        // projection), so one RK4 step per interval is Simpson's rule.
        integrate_over(beta_hat_rad, dt_s, 0.0, |b, tau| {
            let ye = tick.ye_at(tau);
            project(b, p.gamma * delta / delta.hypot(ye) * ye, bound)
        })
        .clamp(-bound, bound)
    }

    fn heading(p: &AlosParams, beta_hat_rad: &f64, tick: &Tick, _: &Measurement) -> f64 {
        wrap_to_pi(tick.gamma_p_rad - beta_hat_rad - (tick.errors.ye_m / p.lookahead_m).atan())
    }

    fn detail(beta_hat_rad: &f64) -> AlosDetail {
        AlosDetail {
            beta_hat_rad: *beta_hat_rad,
        }
    }
}

/// ALOS on a waypoint path.
pub type Alos = PathFollowing<AlosHeading>;

impl Alos {
    /// The crab-angle estimate beta_hat, radians.
    pub fn beta_hat_rad(&self) -> f64 {
        *self.state()
    }
}
