//! Points and vectors of the local NED frame (x North, y East), the one
//! frame of the whole crate. Positions are points, displacements,
//! velocities and directions are vectors, so that the type says which is
//! which: `point - point` is a vector, `point + vector` a point.

use nalgebra::{Point2, Vector2};

/// A position in local NED: x North, y East, metres.
pub type PointNed = Point2<f64>;

/// A displacement (m), velocity (m/s) or unit direction in local NED:
/// x North, y East.
pub type VectorNed = Vector2<f64>;

/// The unit vector (cos angle, sin angle) of a direction `angle_rad`
/// clockwise from North, NED.
pub fn unit_ned(angle_rad: f64) -> VectorNed {
    VectorNed::new(angle_rad.cos(), angle_rad.sin())
}
