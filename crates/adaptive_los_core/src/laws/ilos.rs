//! Integral LOS guidance of E. Borhaug, A. Pavlov and K. Y. Pettersen,
//! "Integral LOS control for path following of underactuated marine surface
//! vessels in the presence of constant ocean currents", 47th IEEE Conference
//! on Decision and Control (CDC), Cancun, 2008, pp. 4984-4991
//! (docs/EQUATIONS.md, "Comparison laws"):
//!
//! ```text
//! psi_d   = gamma_p - atan((ye + sigma y_int) / Delta)
//! y_int'  = Delta ye / ((ye + sigma y_int)^2 + Delta^2)
//! ur_d    = Ut
//! ```
//!
//! The integral state y_int makes ye = 0 the only equilibrium in a constant
//! current; the denominator shrinks its rate when the vessel is far off the
//! line, which limits wind-up. y_int' is dimensionless, so y_int is in
//! seconds and sigma in m/s.
//!
//! Gain choice: linearised about the line (vr = 0, ur = Ut) the loop is
//! ye'' + (Ut / Delta) ye' + (Ut sigma / Delta^2) ye = 0, with damping
//! sqrt(Ut / sigma) / 2 whatever Delta. The default sigma = Ut / 2 = 2.5 m/s
//! (Section VI: Ut = 5 m/s, Delta = 50 m) gives damping 1/sqrt(2) and natural
//! frequency Ut / (sqrt(2) Delta) = 0.071 rad/s.

use crate::angle::wrap_to_pi;
use crate::error::{check, GuidanceError};
use crate::interface::Measurement;
use crate::laws::following::{integrate_over, FollowingParams, HeadingLaw, PathFollowing, Tick};

/// Default integral gain sigma, m/s (damping 1/sqrt(2) at Section VI).
pub const DEFAULT_SIGMA_M_S: f64 = 2.5;

/// Parameters of integral LOS. Defaults: Delta = 50 m, Ut = 5 m/s (Section
/// VI), sigma = [`DEFAULT_SIGMA_M_S`], the input limits of the paper's law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct IlosParams {
    /// Lookahead distance Delta, metres.
    pub lookahead_m: f64,
    /// Speed Ut of the virtual particle, m/s; also the constant surge
    /// reference ur_d.
    pub virtual_speed_m_s: f64,
    /// Integral gain sigma, m/s (> 0).
    pub sigma: f64,
    /// Largest |ur| or |vr| accepted, m/s.
    pub max_relative_speed_m_s: f64,
    /// Longest time step accepted by one call, s.
    pub max_step_s: f64,
}

impl Default for IlosParams {
    fn default() -> Self {
        Self::matching(&FollowingParams::default())
    }
}

impl IlosParams {
    /// The common parameters `f`, default sigma.
    pub fn matching(f: &FollowingParams) -> Self {
        Self {
            lookahead_m: f.lookahead_m,
            virtual_speed_m_s: f.virtual_speed_m_s,
            sigma: DEFAULT_SIGMA_M_S,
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
        check("sigma", self.sigma, self.sigma > 0.0, "must be > 0")
    }
}

/// The ILOS heading law and its integral state y_int (seconds).
#[derive(Debug, Clone, Copy)]
pub enum IlosHeading {}

/// What ILOS adds to every output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlosDetail {
    /// Integral state y_int of Borhaug et al. (2008), seconds (its rate
    /// Delta ye / ((ye + sigma y_int)^2 + Delta^2) is dimensionless).
    pub y_int_s: f64,
}

impl HeadingLaw for IlosHeading {
    type Params = IlosParams;
    type State = f64;
    type Detail = IlosDetail;
    const NAME: &'static str = "ilos";

    fn following(p: &IlosParams) -> FollowingParams {
        p.following()
    }

    fn validate(p: &IlosParams) -> Result<(), GuidanceError> {
        p.validate()
    }

    fn integrate(p: &IlosParams, y_int_s: f64, tick: &Tick, dt_s: f64) -> f64 {
        let (delta, sigma) = (p.lookahead_m, p.sigma);
        let ye_max = tick.ye_start_m.abs().max(tick.errors.ye_m.abs());
        // |d(rate)/d(y_int)| <= sigma (|ye| + Delta) / Delta^2.
        let bound = sigma * (ye_max + delta) / (delta * delta);
        integrate_over(y_int_s, dt_s, bound, |yi, tau| {
            let ye = tick.ye_at(tau);
            let e = ye + sigma * yi;
            delta * ye / (e * e + delta * delta)
        })
    }

    fn heading(p: &IlosParams, y_int_s: &f64, tick: &Tick, _: &Measurement) -> f64 {
        let e = tick.errors.ye_m + p.sigma * y_int_s;
        wrap_to_pi(tick.gamma_p_rad - (e / p.lookahead_m).atan())
    }

    fn detail(y_int_s: &f64) -> IlosDetail {
        IlosDetail { y_int_s: *y_int_s }
    }
}

/// Integral LOS on a waypoint path.
pub type Ilos = PathFollowing<IlosHeading>;

impl Ilos {
    /// The integral state y_int, seconds.
    pub fn y_int_s(&self) -> f64 {
        *self.state()
    }
}
