//! Errors of the guidance core.

use thiserror::Error;

/// Everything the core can refuse. Each variant names the offending field so a
/// node can log one clear line and keep running.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GuidanceError {
    /// A parameter is outside its valid range; `reason` says which range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// The along-track observer matrix A of eq. (41) is not Hurwitz.
    #[error("along-track observer gains are not Hurwitz (eq. 41): kx + k3 = {kx_plus_k3} and k4 = {k4} must both be > 0")]
    NotHurwitz {
        /// kx + k3, must be > 0.
        kx_plus_k3: f64,
        /// k4, must be > 0.
        k4: f64,
    },
    /// The observers would be too fast for the integrator over one step.
    #[error("the fastest observer rate (k1 + max_relative_speed_m_s / lookahead_m, kx + k3, sqrt(k2), sqrt(|k4|)) is {rate_per_s:.4e} 1/s; with max_step_s = {max_step_s} s it must be <= {limit_per_s:.4e} 1/s, or RK4 cannot integrate a step stably (lower the gains or max_step_s, or raise lookahead_m)")]
    TooStiff {
        /// The fastest rate, 1/s.
        rate_per_s: f64,
        /// The largest allowed with this max_step_s, 1/s.
        limit_per_s: f64,
        /// max_step_s, s.
        max_step_s: f64,
    },
    /// The waypoint list cannot define a path.
    #[error("invalid path: {0}")]
    InvalidPath(String),
    /// A measurement field is not finite.
    #[error("invalid measurement: `{field}` = {value} is not finite")]
    NonFiniteInput {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A relative speed beyond `max_relative_speed_m_s`.
    #[error("invalid measurement: `{field}` = {value} m/s exceeds the limit of {max} m/s")]
    SpeedOutOfRange {
        /// Field name.
        field: &'static str,
        /// Offending value, m/s.
        value: f64,
        /// The limit, m/s.
        max: f64,
    },
    /// The time step is not finite, not positive, or longer than allowed.
    #[error("invalid time step dt = {dt_s} s: must be finite, > 0 and <= {max_s} s")]
    InvalidTimeStep {
        /// Offending step, s.
        dt_s: f64,
        /// Longest step accepted, s.
        max_s: f64,
    },
    /// A guidance law name that is not `adaptive`, `los`, `ilos` or `alos`.
    #[error("unknown guidance law `{0}`: expected one of {names}", names = crate::LawKind::NAMES.join(", "))]
    UnknownLaw(String),
}

/// `Ok` when `value` is finite and `ok` holds, else the
/// [`GuidanceError::InvalidParameter`] naming `name` and `reason`.
pub fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), GuidanceError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(GuidanceError::InvalidParameter {
            name,
            value,
            reason,
        })
    }
}
