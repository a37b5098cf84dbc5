//! The heading and surge references of the paper's law: alpha_y of
//! eqs. (26)-(28), zeta_t and xi_t of eqs. (34)-(35) and u_rd of eq. (37)
//! (docs/EQUATIONS.md; (35) with its corrected sign).

use super::params::AdaptiveLosParams;
use super::state::{Drive, ObserverState};

/// |zeta_t| is kept below this (radians, 85 deg). The law assumes
/// |zeta_t| < 90 deg; at 90 deg eq. (37) needs infinite speed.
pub const ZETA_T_MAX_RAD: f64 = 85.0 * std::f64::consts::PI / 180.0;

/// tan(ZETA_T_MAX_RAD), the largest xi_t of eq. (35) (checked by a test).
const XI_T_MAX: f64 = 11.430_052_302_761_348;

/// alpha_y of eqs. (26)-(28), metres, for the estimate `theta_y_hat_m_s`
/// and the relative speed `ur_total_m_s` = Ur.
pub(crate) fn alpha_y_m(p: &AdaptiveLosParams, theta_y_hat_m_s: f64, ur_total_m_s: f64) -> f64 {
    // eq. (28), applied below epsilon rather than only at Ur = 0 so that
    // a tiny Ur cannot make s huge; |s| <= s_max keeps the root real.
    let sigma = if ur_total_m_s < p.epsilon_m_s {
        p.epsilon_m_s
    } else {
        0.0
    };
    let u = ur_total_m_s + sigma;
    // eqs. (26)-(27) with s = theta_y_hat / u clamped to +-s_max:
    // s / sqrt(1 - s^2) = theta / sqrt(u^2 - theta^2) for u > 0, one
    // division and one root fewer on the observers' critical path.
    let theta = theta_y_hat_m_s.clamp(-p.s_max * u, p.s_max * u);
    p.lookahead_m * (theta / (u * u - theta * theta).sqrt()).clamp(-p.alpha_sat, p.alpha_sat)
}

/// The surge reference of eq. (37) and what it is built from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SurgeReference {
    /// alpha_y, eq. (26), metres.
    pub alpha_y_m: f64,
    /// e = ye + alpha_y, metres.
    pub e_m: f64,
    /// u_rd after the optional limits, m/s.
    pub u_rd_m_s: f64,
    /// u_rd of eq. (37) before the limits, m/s.
    pub u_rd_raw_m_s: f64,
    /// sqrt(1 + xi_t^2) = 1 / cos(zeta_t), of eq. (37) (zeta_t clamped).
    pub sec_zeta_t: f64,
    /// The limits clipped it.
    pub limited: bool,
}

/// Eqs. (26), (34)-(37): u_rd at observer state `o` and drive `d`.
pub(crate) fn surge_reference(
    p: &AdaptiveLosParams,
    o: &ObserverState,
    d: &Drive,
) -> SurgeReference {
    let alpha_y_m = alpha_y_m(p, o.theta_y_hat_m_s, d.relative_speed_m_s());
    let e_m = d.ye_m + alpha_y_m;
    let (num, den) = zeta_t_parts(d, e_m, p);
    // eq. (35), corrected: xi_t = tan(zeta_t) = num / den while
    // |zeta_t| < 90 deg (den > 0); zeta_t is clamped to +-85 deg.
    let xi_t = if den > 0.0 && num.abs() <= XI_T_MAX * den {
        num / den
    } else {
        XI_T_MAX.copysign(num.atan2(den))
    };
    // eq. (37), alpha_x = -theta_x_hat
    let sec_zeta_t = (1.0 + xi_t * xi_t).sqrt();
    let u_rd_raw =
        -d.vr_m_s * xi_t + sec_zeta_t * (p.virtual_speed_m_s - o.theta_x_hat_m_s - p.kx * d.xe_m);
    let u_rd_m_s = u_rd_raw
        .max(p.u_rd_min_m_s.unwrap_or(f64::NEG_INFINITY))
        .min(p.u_rd_max_m_s.unwrap_or(f64::INFINITY));
    SurgeReference {
        alpha_y_m,
        e_m,
        u_rd_m_s,
        u_rd_raw_m_s: u_rd_raw,
        sec_zeta_t,
        limited: u_rd_m_s != u_rd_raw,
    }
}

/// zeta_t = beta_r + atan(e / Delta), eq. (34), with beta_r = atan2(vr, ur),
/// is the argument of (ur + i vr)(Delta + i e): returns its imaginary and
/// real parts (vr Delta + ur e, ur Delta - vr e), so that
/// zeta_t = atan2(num, den) and, eq. (35) corrected, tan(zeta_t) = num / den.
///
/// Below a relative speed of `epsilon_m_s` (sigma's threshold of eq. (28))
/// the direction of (ur, vr) is sensor noise, and beta_r is taken as 0:
/// otherwise ur = +1e-300 and -1e-300 would turn psi_d by pi. Astern
/// motion above it keeps its true beta_r (pi for pure astern).
pub(crate) fn zeta_t_parts(d: &Drive, e_m: f64, p: &AdaptiveLosParams) -> (f64, f64) {
    let (ur, vr) = if d.ur_m_s.hypot(d.vr_m_s) < p.epsilon_m_s {
        (1.0, 0.0)
    } else {
        (d.ur_m_s, d.vr_m_s)
    };
    (vr * p.lookahead_m + ur * e_m, ur * p.lookahead_m - vr * e_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::wrap_to_pi;

    /// A relative speed below epsilon has no direction: +-1e-300 m/s (and
    /// any noise below 1 mm/s) give the same zeta_t, that of rest.
    #[test]
    fn a_speed_below_epsilon_gives_the_zeta_t_of_rest() {
        let p = AdaptiveLosParams::default();
        let zeta = |ur: f64, vr: f64| {
            let d = Drive {
                xe_m: 0.0,
                ye_m: 5.0,
                ur_m_s: ur,
                vr_m_s: vr,
            };
            let (num, den) = zeta_t_parts(&d, 5.0, &p);
            num.atan2(den)
        };
        let rest = zeta(0.0, 0.0);
        for (ur, vr) in [(1e-300, 0.0), (-1e-300, 0.0), (0.0, -5e-4), (-7e-4, 7e-4)] {
            assert_eq!(zeta(ur, vr), rest, "{ur} {vr}");
        }
        // Astern at 1 m/s: beta_r = pi, as the paper's kinematics say.
        assert!((wrap_to_pi(zeta(-1.0, 0.0) - rest) - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn xi_t_max_is_tan_of_zeta_t_max() {
        assert!((XI_T_MAX - ZETA_T_MAX_RAD.tan()).abs() < 1e-12);
    }

    /// The one-atan2 form of eqs. (15), (34)-(35) against the direct one
    /// (beta_r + atan(e / Delta), wrapped, clamped, tangent), over every
    /// quadrant of (ur, vr) and both signs of e.
    #[test]
    fn zeta_t_parts_match_the_direct_formulas() {
        let delta = 50.0;
        let p = AdaptiveLosParams {
            lookahead_m: delta,
            ..AdaptiveLosParams::default()
        };
        for &(ur, vr) in &[
            (5.0, 0.0),
            (4.0, 1.5),
            (4.0, -1.5),
            (-3.0, 0.5),
            (0.2, 3.0),
            (0.0, 0.0),
            (-2.0, -2.0),
        ] {
            for &e in &[0.0, 10.0, -30.0, 400.0, -400.0] {
                let d = Drive {
                    xe_m: 0.0,
                    ye_m: e,
                    ur_m_s: ur,
                    vr_m_s: vr,
                };
                let (num, den) = zeta_t_parts(&d, e, &p);
                let beta_r = f64::atan2(vr, ur);
                let zeta = wrap_to_pi(beta_r + (e / delta).atan());
                let diff = wrap_to_pi(num.atan2(den) - zeta);
                assert!(diff.abs() < 1e-12, "ur {ur} vr {vr} e {e}: {diff}");
                let xi = zeta.clamp(-ZETA_T_MAX_RAD, ZETA_T_MAX_RAD).tan();
                let xi_ratio = if den > 0.0 && num.abs() <= XI_T_MAX * den {
                    num / den
                } else {
                    XI_T_MAX.copysign(num.atan2(den))
                };
                assert!(
                    (xi - xi_ratio).abs() < 1e-9 * xi.abs().max(1.0),
                    "{xi} {xi_ratio}"
                );
            }
        }
    }
}
