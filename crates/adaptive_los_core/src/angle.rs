//! Angle helpers. Every angle inside the crate is in radians.

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (-pi, pi], the convention of eq. (45) and of every
/// published heading.
pub fn wrap_to_pi(angle_rad: f64) -> f64 {
    let wrapped = (angle_rad + PI).rem_euclid(TAU) - PI;
    // rem_euclid maps +pi to -pi; the half-open interval keeps +pi.
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_half_open_interval() {
        assert_eq!(wrap_to_pi(PI), PI);
        assert_eq!(wrap_to_pi(-PI), PI);
        assert!((wrap_to_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_to_pi(-0.5 - TAU) + 0.5).abs() < 1e-12);
        assert!((wrap_to_pi(0.25)) == 0.25);
    }
}
