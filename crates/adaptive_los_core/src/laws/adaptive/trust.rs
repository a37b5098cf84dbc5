//! Beyond the paper: what the law does when the vessel cannot do what the
//! paper assumes (ur = u_rd in (38), psi = psi_d in (16)), where the route
//! ends, and how sure the current estimate is (docs/EQUATIONS.md,
//! section 10.1). Each rule is inactive while the vessel follows the
//! references, so the paper's law is then unchanged to the bit.

use crate::angle::wrap_to_pi;

/// What the virtual particle does past the last waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum EndOfPath {
    /// The paper's: on along the extension of the last segment, forever.
    #[default]
    Continue,
    /// The particle stops at the last waypoint; once the vessel has passed
    /// it the route is complete: u_rd = 0, heading along the last segment,
    /// the current estimate held.
    Stop,
}

impl EndOfPath {
    /// Every choice, as parameters and scenario files name them.
    pub const NAMES: [&'static str; 2] = ["continue", "stop"];

    /// The name of this choice.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The choice named `s`, if any.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "continue" => Some(Self::Continue),
            "stop" => Some(Self::Stop),
            _ => None,
        }
    }
}

/// How far the current estimate can be trusted, for the user.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EstimateStatus {
    /// The observers are learning: the uncertainty is above
    /// `converged_tol_m_s`, or they have not learned for
    /// `follow_window_s` yet.
    Converging,
    /// Uncertainty below `converged_tol_m_s` after at least
    /// `follow_window_s` of learning.
    Converged,
    /// Adaptation is held (the vessel does not follow the references, the
    /// route is complete, or the caller holds it): the value is the last
    /// one learned.
    Held,
    /// The estimate is a bound, not a value: |theta_y_hat| sits on the
    /// projection bound M_theta, or |theta_y_hat| >= Ur (the paper's
    /// assumption |theta_y| < Ur fails).
    Invalid,
}

impl EstimateStatus {
    /// The status as the node's topics spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Converging => "converging",
            Self::Converged => "converged",
            Self::Held => "held",
            Self::Invalid => "invalid",
        }
    }
}

/// The current estimate's status and its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimateQuality {
    /// What the estimate is worth now.
    pub status: EstimateStatus,
    /// Uncertainty of the current velocity (Vx_hat, Vy_hat), m/s: the
    /// envelope over `follow_window_s` of the observer errors implied by
    /// the innovations, (kx + k3) |xe - xe_hat| along and
    /// (k1 + Ur / sqrt(Delta^2 + e^2)) |ye - ye_hat| across (section 10.1).
    pub uncertainty_m_s: f64,
    /// Seconds of adaptation (not held) since the law started, s.
    pub learned_s: f64,
}

/// How the vessel followed the previous step's references, and what the
/// law does about it over the next interval.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Following {
    /// ur falls short of u_rd: the shortfall, low-passed over
    /// `follow_window_s` (so that sensor noise on either does not count),
    /// is above half of `follow_surge_tol_m_s`. theta_x_hat is held over
    /// this interval, since (38) does not describe such a step.
    pub surge_short: bool,
    /// This sample's heading is more than `follow_heading_tol_rad` off the
    /// previous psi_d: theta_y_hat is held, since (16) assumes psi = psi_d.
    pub heading_off: bool,
    /// The shortfall has lasted (its low-pass over `follow_window_s` is
    /// above `follow_surge_tol_m_s`): the hull cannot make u_rd. The
    /// particle then moves at the speed the hull makes, which restores
    /// (38), and adaptation resumes.
    pub hull_slow: bool,
    /// The low-passed shortfall u_rd - ur, m/s.
    pub shortfall_m_s: f64,
}

/// The state of the follow check between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct FollowCheck {
    pub now: Following,
    /// (psi_d, u_rd) of the previous step.
    pub prev_refs: Option<(f64, f64)>,
}

/// Tolerances of the follow check.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FollowTolerances {
    pub window_s: f64,
    pub surge_m_s: f64,
    pub heading_rad: f64,
}

impl FollowCheck {
    /// The check after a sample (ur, heading) taken `dt_s` after the
    /// previous references were given. On the first step of a run there
    /// is nothing to compare with.
    pub fn update(
        &self,
        tol: &FollowTolerances,
        ur_m_s: f64,
        heading_rad: f64,
        dt_s: f64,
    ) -> Following {
        let Some((psi_d_rad, u_rd_m_s)) = self.prev_refs else {
            return Following::default();
        };
        let short_m_s = u_rd_m_s - ur_m_s;
        let was = self.now;
        let shortfall_m_s = was.shortfall_m_s
            + (1.0 - (-dt_s / tol.window_s).exp()) * (short_m_s - was.shortfall_m_s);
        // Hysteresis: confirmed above the tolerance, released below half.
        let hull_slow = if was.hull_slow {
            shortfall_m_s > 0.5 * tol.surge_m_s
        } else {
            shortfall_m_s > tol.surge_m_s
        };
        Following {
            surge_short: shortfall_m_s > 0.5 * tol.surge_m_s,
            heading_off: wrap_to_pi(heading_rad - psi_d_rad).abs() > tol.heading_rad,
            hull_slow,
            shortfall_m_s,
        }
    }
}

/// The particle speed over the next interval, m/s, and whether (38)
/// holds at it (section 10.1). With u_raw the reference of (37) before
/// the limits and u_made the surge the vessel is expected to make, the
/// speed Ut - (u_raw - u_made) cos(zeta_t) turns (36) into (38) exactly;
/// it is Ut whenever u_made = u_raw. The particle never runs backwards:
/// clamped at 0, (38) fails and theta_x_hat must be held.
pub(crate) fn particle_speed_m_s(
    virtual_speed_m_s: f64,
    u_raw_m_s: f64,
    u_made_m_s: f64,
    cos_zeta_t: f64,
) -> (f64, bool) {
    let speed = virtual_speed_m_s - (u_raw_m_s - u_made_m_s) * cos_zeta_t;
    if speed >= 0.0 {
        (speed, true)
    } else {
        (0.0, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: FollowTolerances = FollowTolerances {
        window_s: 5.0,
        surge_m_s: 0.3,
        heading_rad: 0.35,
    };

    fn run(check: &mut FollowCheck, u_rd: f64, ur: f64, seconds: f64) -> Following {
        let dt = 0.1;
        for _ in 0..(seconds / dt).round() as usize {
            check.now = check.update(&TOL, ur, 0.0, dt);
            check.prev_refs = Some((0.0, u_rd));
        }
        check.now
    }

    /// A hull 1 m/s short is confirmed slow once the low-pass crosses
    /// 0.3 m/s: 1 - exp(-t / 5) = 0.3 at t = 1.78 s; released once the
    /// shortfall's low-pass falls below 0.15 m/s.
    #[test]
    fn a_lasting_shortfall_is_confirmed_and_released_with_hysteresis() {
        let mut c = FollowCheck {
            prev_refs: Some((0.0, 3.0)),
            ..FollowCheck::default()
        };
        assert!(!run(&mut c, 3.0, 2.0, 1.7).hull_slow);
        let f = run(&mut c, 3.0, 2.0, 0.2);
        assert!(f.hull_slow && f.surge_short, "{f:?}");
        // Following again (after one sample that still compares with the
        // old u_rd): released when s0 exp(-t / 5) = 0.15.
        run(&mut c, 2.0, 2.0, 0.1);
        let s0 = c.now.shortfall_m_s;
        let t_release = 5.0 * (s0 / 0.15).ln();
        assert!(run(&mut c, 2.0, 2.0, t_release - 0.2).hull_slow);
        assert!(!run(&mut c, 2.0, 2.0, 0.4).hull_slow);
    }

    /// A one-sample lag of a 20 m/s start (the paper's first u_rd) moves
    /// the low-pass by 20 (1 - exp(-0.05 / 5)) = 0.199 m/s: short (above
    /// 0.15 m/s), not slow.
    #[test]
    fn one_late_sample_is_not_a_slow_hull() {
        let c = FollowCheck {
            prev_refs: Some((0.0, 19.9)),
            ..FollowCheck::default()
        };
        let f = c.update(&TOL, 0.0, 0.0, 0.05);
        assert!(f.surge_short && !f.hull_slow, "{f:?}");
        assert!((f.shortfall_m_s - 19.9 * (1.0 - (-0.01f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn particle_speed_is_ut_when_nothing_is_clipped_and_never_negative() {
        assert_eq!(particle_speed_m_s(5.0, 7.3, 7.3, 0.8), (5.0, true));
        // 1 m/s short at zeta_t = 0: the particle slows by 1 m/s.
        assert_eq!(particle_speed_m_s(3.0, 3.0, 2.0, 1.0), (2.0, true));
        assert_eq!(particle_speed_m_s(3.0, 20.0, 2.0, 1.0), (0.0, false));
        // A lower limit that lifts u_rd (vessel far ahead): the particle
        // runs faster to meet it.
        assert_eq!(particle_speed_m_s(3.0, -1.0, 0.0, 1.0), (4.0, true));
    }
}
