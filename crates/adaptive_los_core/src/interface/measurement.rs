//! What the vessel's navigation reports at one instant: the input of every
//! guidance step.

use crate::error::GuidanceError;
use crate::frames::PointNed;

/// Position, heading and through-water velocity at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Position (x North, y East), metres, local NED.
    pub position_ned: PointNed,
    /// Heading psi, radians clockwise from North. Not used by the laws
    /// (eq. 15 needs only the sideslip), kept for logging and checks.
    pub heading_rad: f64,
    /// Relative (through-water) surge speed ur, body x forward, m/s.
    pub ur_m_s: f64,
    /// Relative (through-water) sway speed vr, body y starboard, m/s.
    pub vr_m_s: f64,
}

impl Measurement {
    /// Rejects non-finite fields and relative speeds beyond `max_speed_m_s`.
    ///
    /// # Errors
    /// The first non-finite field, or a speed component beyond the limit.
    pub fn validate(&self, max_speed_m_s: f64) -> Result<(), GuidanceError> {
        for (field, value) in [
            ("position_ned.north", self.position_ned.x),
            ("position_ned.east", self.position_ned.y),
            ("heading_rad", self.heading_rad),
            ("ur_m_s", self.ur_m_s),
            ("vr_m_s", self.vr_m_s),
        ] {
            if !value.is_finite() {
                return Err(GuidanceError::NonFiniteInput { field, value });
            }
        }
        check_speed("ur_m_s", self.ur_m_s, max_speed_m_s)?;
        check_speed("vr_m_s", self.vr_m_s, max_speed_m_s)
    }

    /// Relative speed Ur = hypot(ur, vr), eq. (4).
    pub fn relative_speed_m_s(&self) -> f64 {
        self.ur_m_s.hypot(self.vr_m_s)
    }
}

/// A relative speed component, measured or tried by the ideal loop, must
/// be finite and at most `max_m_s` in size.
///
/// # Errors
/// Not finite, or beyond `max_m_s`.
pub fn check_speed(field: &'static str, value: f64, max_m_s: f64) -> Result<(), GuidanceError> {
    if !value.is_finite() {
        return Err(GuidanceError::NonFiniteInput { field, value });
    }
    if value.abs() > max_m_s {
        return Err(GuidanceError::SpeedOutOfRange {
            field,
            value,
            max: max_m_s,
        });
    }
    Ok(())
}

/// A time step `dt_s` must be finite, > 0 and at most `max_s`.
///
/// # Errors
/// [`GuidanceError::InvalidTimeStep`] otherwise.
pub fn check_time_step(dt_s: f64, max_s: f64) -> Result<(), GuidanceError> {
    if dt_s.is_finite() && dt_s > 0.0 && dt_s <= max_s {
        Ok(())
    } else {
        Err(GuidanceError::InvalidTimeStep { dt_s, max_s })
    }
}
