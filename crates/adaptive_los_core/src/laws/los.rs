//! Conventional LOS guidance, eq. (14) of Lekkas & Fossen (2014)
//! (docs/EQUATIONS.md):
//!
//! ```text
//! psi_d = gamma_p - beta_r + atan(-ye / Delta)          (14)
//! ur_d  = Ut
//! ```
//!
//! The law has no state and no knowledge of the current. In a constant
//! current with cross-path component theta_y and a vessel without sway
//! (beta_r = 0, ur = Ut) the cross-track dynamics (13) settle where
//! Ut sin(atan(-ye/Delta)) + theta_y = 0, that is at the steady offset
//!
//! ```text
//! ye_ss = Delta tan(asin(theta_y / Ut))
//! ```
//!
//! (see [`los_steady_cross_track_m`]), and the along-track error drifts at
//! Ut cos(asin(theta_y / Ut)) + theta_x - Ut.

use crate::angle::wrap_to_pi;
use crate::error::GuidanceError;
use crate::interface::Measurement;
use crate::laws::following::{FollowingParams, HeadingLaw, PathFollowing, Tick};

/// Parameters of conventional LOS: only the common ones.
pub type LosParams = FollowingParams;

/// The steady cross-track offset of conventional LOS with ur = Ut and no
/// sway in a cross-path current theta_y: Delta tan(asin(theta_y / Ut)),
/// metres (same sign as theta_y). `None` when |theta_y| >= Ut: then no
/// heading holds the line.
pub fn los_steady_cross_track_m(
    lookahead_m: f64,
    virtual_speed_m_s: f64,
    theta_y_m_s: f64,
) -> Option<f64> {
    let s = theta_y_m_s / virtual_speed_m_s;
    (s.abs() < 1.0).then(|| lookahead_m * s.asin().tan())
}

/// Eq. (14) as a [`HeadingLaw`].
#[derive(Debug, Clone, Copy)]
pub enum LosHeading {}

impl HeadingLaw for LosHeading {
    type Params = LosParams;
    type State = ();
    type Detail = ();
    const NAME: &'static str = "los";

    fn following(p: &LosParams) -> FollowingParams {
        *p
    }

    fn validate(p: &LosParams) -> Result<(), GuidanceError> {
        p.validate()
    }

    fn integrate(_: &LosParams, (): (), _: &Tick, _: f64) {}

    fn heading(p: &LosParams, (): &(), tick: &Tick, meas: &Measurement) -> f64 {
        // beta_r = atan2(vr, ur), eq. (4); eq. (14).
        let beta_r = meas.vr_m_s.atan2(meas.ur_m_s);
        wrap_to_pi(tick.gamma_p_rad - beta_r + (-tick.errors.ye_m / p.lookahead_m).atan())
    }

    fn detail((): &()) {}
}

/// Conventional LOS (eq. 14) on a waypoint path.
pub type Los = PathFollowing<LosHeading>;
