//! Frames at the edge: which convention a message's `frame_id` names, and
//! the conversions into the one convention inside (local NED, body FRD).
//!
//! One rule for every input (REP 103 / REP 105):
//!
//! | `frame_id`                          | world frame | body frame |
//! |-------------------------------------|-------------|------------|
//! | `ned`, or ends in `_ned`            | NED         |            |
//! | any other name (`map`, `odom`, ...) | ENU         |            |
//! | ends in `_frd`                      |             | FRD        |
//! | any other name (`base_link`, ...)   |             | FLU        |
//! | empty                               | the node's defaults (parameters) ||
//!
//! No DDS and no message types: plain numbers in, NED/FRD numbers out, so
//! the rule and every conversion are tested here.

use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::str::FromStr;

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::{PointNed, VectorNed};

/// Axes of a world (earth-fixed, local tangent plane) frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WorldFrame {
    /// x North, y East, z Down; yaw clockwise from North.
    Ned,
    /// x East, y North, z Up (REP 105 `map`, `odom`, `earth`); yaw
    /// counter-clockwise from East (REP 103).
    Enu,
}

/// Axes of a body-fixed frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyFrame {
    /// x forward, y starboard (right), z down: the paper's.
    Frd,
    /// x forward, y port (left), z up (REP 103 `base_link`).
    Flu,
}

impl WorldFrame {
    /// The frame a `frame_id` names; `default` for an empty one.
    pub fn of(frame_id: &str, default: WorldFrame) -> WorldFrame {
        let id = frame_id.trim_start_matches('/');
        if id.is_empty() {
            default
        } else if id == "ned" || id.ends_with("_ned") {
            WorldFrame::Ned
        } else {
            WorldFrame::Enu
        }
    }

    /// The name the node gives its outputs in this frame when no input
    /// named one: `ned` or REP 105's `map`.
    pub fn default_id(self) -> &'static str {
        match self {
            WorldFrame::Ned => "ned",
            WorldFrame::Enu => "map",
        }
    }

    /// A point (x, y) of this frame in NED.
    pub fn point_to_ned(self, x: f64, y: f64) -> PointNed {
        let v = self.vector_to_ned(x, y);
        PointNed::new(v.x, v.y)
    }

    /// A vector (x, y) of this frame in NED. ENU and NED swap the
    /// horizontal axes (and flip z, which is not used).
    pub fn vector_to_ned(self, x: f64, y: f64) -> VectorNed {
        match self {
            WorldFrame::Ned => VectorNed::new(x, y),
            WorldFrame::Enu => VectorNed::new(y, x),
        }
    }

    /// A NED vector as (x, y) of this frame (the swap is its own inverse).
    pub fn vector_from_ned(self, v: VectorNed) -> (f64, f64) {
        let w = self.vector_to_ned(v.x, v.y);
        (w.x, w.y)
    }

    /// A yaw angle of this frame as a NED heading, in (-pi, pi]: ENU yaw
    /// is counter-clockwise from East, NED heading clockwise from North,
    /// so psi = pi/2 - yaw. Also the map for directions (of the current).
    pub fn yaw_to_heading(self, yaw_rad: f64) -> f64 {
        match self {
            WorldFrame::Ned => wrap_to_pi(yaw_rad),
            WorldFrame::Enu => wrap_to_pi(FRAC_PI_2 - yaw_rad),
        }
    }

    /// A NED heading as a yaw of this frame (the map is its own inverse).
    pub fn heading_to_yaw(self, heading_rad: f64) -> f64 {
        self.yaw_to_heading(heading_rad)
    }
}

impl BodyFrame {
    /// The frame a `frame_id` names; `default` for an empty one.
    pub fn of(frame_id: &str, default: BodyFrame) -> BodyFrame {
        let id = frame_id.trim_start_matches('/');
        if id.is_empty() {
            default
        } else if id.ends_with("_frd") {
            BodyFrame::Frd
        } else {
            BodyFrame::Flu
        }
    }

    /// A body velocity (x, y) of this frame as FRD (ur, vr): FLU's y
    /// points to port, FRD's to starboard.
    pub fn velocity_to_frd(self, x: f64, y: f64) -> (f64, f64) {
        match self {
            BodyFrame::Frd => (x, y),
            BodyFrame::Flu => (x, -y),
        }
    }

    /// The world frame an orientation reported in this body frame is
    /// relative to when the message names no world frame (`sensor_msgs/Imu`
    /// carries only the sensor's frame): ENU for FLU per REP 103/145,
    /// NED for an FRD sensor (PX4 and marine INS convention).
    pub fn implied_world(self) -> WorldFrame {
        match self {
            BodyFrame::Frd => WorldFrame::Ned,
            BodyFrame::Flu => WorldFrame::Enu,
        }
    }
}

/// The heading (NED, rad, in (-pi, pi]) of a body whose orientation in
/// `world` is the unit quaternion (x, y, z, w): the direction of the body's
/// x axis (forward in both FRD and FLU) projected on the horizontal plane.
/// Right for any roll and pitch, and for either body convention.
///
/// `None` when the quaternion is not finite, far from unit length, or
/// points the bow straight up or down (no heading).
pub fn heading_of_quaternion(world: WorldFrame, q: [f64; 4]) -> Option<f64> {
    let [x, y, z, w] = q;
    let n2 = x * x + y * y + z * z + w * w;
    if !n2.is_finite() || (n2 - 1.0).abs() > 0.1 {
        return None;
    }
    // First column of the rotation matrix: the body x axis in world axes.
    let fx = 1.0 - 2.0 * (y * y + z * z) / n2;
    let fy = 2.0 * (x * y + w * z) / n2;
    if fx.hypot(fy) < 1e-6 {
        return None;
    }
    let forward_ned = world.vector_to_ned(fx, fy);
    Some(forward_ned.y.atan2(forward_ned.x))
}

/// The quaternion (x, y, z, w) of a level body with NED heading
/// `heading_rad`, in `world` (what the sim's Odometry carries).
pub fn quaternion_of_heading(world: WorldFrame, heading_rad: f64) -> [f64; 4] {
    let yaw = world.heading_to_yaw(heading_rad);
    let (s, c) = (0.5 * yaw).sin_cos();
    [0.0, 0.0, s, c]
}

impl FromStr for WorldFrame {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "ned" => Ok(WorldFrame::Ned),
            "enu" => Ok(WorldFrame::Enu),
            _ => Err(format!("unknown world frame {s:?} (ned or enu)")),
        }
    }
}

impl fmt::Display for WorldFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            WorldFrame::Ned => "ned",
            WorldFrame::Enu => "enu",
        })
    }
}

impl FromStr for BodyFrame {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "frd" => Ok(BodyFrame::Frd),
            "flu" => Ok(BodyFrame::Flu),
            _ => Err(format!("unknown body frame {s:?} (frd or flu)")),
        }
    }
}

impl fmt::Display for BodyFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BodyFrame::Frd => "frd",
            BodyFrame::Flu => "flu",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_4, PI};

    #[test]
    fn the_rule_reads_frame_names() {
        use BodyFrame::*;
        use WorldFrame::*;
        for (id, w) in [
            ("ned", Ned),
            ("/ned", Ned),
            ("local_ned", Ned),
            ("map", Enu),
            ("odom", Enu),
            ("earth", Enu),
            ("nedmap", Enu),
            ("", Ned),
        ] {
            assert_eq!(WorldFrame::of(id, Ned), w, "{id:?}");
        }
        assert_eq!(WorldFrame::of("", Enu), Enu);
        for (id, b) in [
            ("base_link_frd", Frd),
            ("imu_frd", Frd),
            ("base_link", Flu),
            ("imu_link", Flu),
            ("", Frd),
        ] {
            assert_eq!(BodyFrame::of(id, Frd), b, "{id:?}");
        }
        assert_eq!(BodyFrame::of("", Flu), Flu);
    }

    #[test]
    fn enu_points_and_yaws_become_ned() {
        // 3 m East, 4 m North.
        let p = WorldFrame::Enu.point_to_ned(3.0, 4.0);
        assert_eq!((p.x, p.y), (4.0, 3.0));
        // ENU yaw 0 (facing East) is NED heading pi/2; yaw pi/2 (North) is 0.
        assert!((WorldFrame::Enu.yaw_to_heading(0.0) - FRAC_PI_2).abs() < 1e-15);
        assert!(WorldFrame::Enu.yaw_to_heading(FRAC_PI_2).abs() < 1e-15);
        // Facing South-West: ENU yaw -3pi/4; NED heading pi/2 + 3pi/4, wrapped.
        assert!((WorldFrame::Enu.yaw_to_heading(-3.0 * FRAC_PI_4) + 3.0 * FRAC_PI_4).abs() < 1e-12);
        for a in [-3.0, -1.0, 0.3, 2.9] {
            let w = WorldFrame::Enu;
            assert!((w.heading_to_yaw(w.yaw_to_heading(a)) - a).abs() < 1e-12);
        }
    }

    #[test]
    fn flu_sway_and_turn_flip_sign() {
        assert_eq!(BodyFrame::Flu.velocity_to_frd(2.0, 0.5), (2.0, -0.5));
        assert_eq!(BodyFrame::Frd.velocity_to_frd(2.0, 0.5), (2.0, 0.5));
    }

    #[test]
    fn quaternion_heading_in_both_worlds_and_with_roll_and_pitch() {
        for heading in [-PI + 0.01, -2.0, -0.5, 0.0, 0.7, 2.5, PI] {
            for world in [WorldFrame::Ned, WorldFrame::Enu] {
                let q = quaternion_of_heading(world, heading);
                let h = heading_of_quaternion(world, q).unwrap();
                assert!(wrap_to_pi(h - heading).abs() < 1e-12, "{world} {heading}");
            }
        }
        // ENU yaw 30 deg (heading 60 deg), then 20 deg roll about the body
        // x axis and 10 deg pitch: the bow still points at heading 60 deg.
        let yaw = 30f64.to_radians();
        let (pitch, roll) = (10f64.to_radians(), 20f64.to_radians());
        let (cy, sy) = ((0.5 * yaw).cos(), (0.5 * yaw).sin());
        let (cp, sp) = ((0.5 * pitch).cos(), (0.5 * pitch).sin());
        let (cr, sr) = ((0.5 * roll).cos(), (0.5 * roll).sin());
        let q = [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ];
        let h = heading_of_quaternion(WorldFrame::Enu, q).unwrap();
        assert!((h - 60f64.to_radians()).abs() < 1e-12, "{}", h.to_degrees());
        // Not a rotation, or bow vertical: no heading.
        assert_eq!(heading_of_quaternion(WorldFrame::Ned, [0.0; 4]), None);
        assert_eq!(
            heading_of_quaternion(WorldFrame::Ned, [f64::NAN, 0.0, 0.0, 1.0]),
            None
        );
        let up = (0.5 * -FRAC_PI_2).sin_cos();
        assert_eq!(
            heading_of_quaternion(WorldFrame::Enu, [0.0, up.0, 0.0, up.1]),
            None
        );
    }

    #[test]
    fn imu_world_follows_its_body_frame() {
        assert_eq!(BodyFrame::Flu.implied_world(), WorldFrame::Enu);
        assert_eq!(BodyFrame::Frd.implied_world(), WorldFrame::Ned);
    }
}
