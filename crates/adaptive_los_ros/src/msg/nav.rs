//! The REP 105 navigation messages a vessel stack publishes: odometry,
//! satellite fixes, IMU orientation, and the stamped orientation the node
//! answers with. Field order and types as the `.msg` files.

use serde::de::{Error as _, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{Header, Pose, Quaternion, Twist, Vector3};

/// A row-major 6x6 covariance (`float64[36]`): serde derives arrays only
/// up to 32, so this one is written as the CDR fixed array by hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance6(pub [f64; 36]);

impl Default for Covariance6 {
    fn default() -> Self {
        Covariance6([0.0; 36])
    }
}

impl Serialize for Covariance6 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance6 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Covariance6;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 doubles")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance6, A::Error> {
                let mut out = [0.0; 36];
                for (k, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(k, &self))?;
                }
                Ok(Covariance6(out))
            }
        }
        d.deserialize_tuple(36, V)
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// Pose.
    pub pose: Pose,
    /// Row-major (x, y, z, rot x, rot y, rot z).
    pub covariance: Covariance6,
}
ros_message!(PoseWithCovariance, "geometry_msgs", "PoseWithCovariance", [
    pose: nested::<Pose>(), covariance: base(FLOAT64).array(36),
]);

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// Twist.
    pub twist: Twist,
    /// Row-major (x, y, z, rot x, rot y, rot z).
    pub covariance: Covariance6,
}
ros_message!(TwistWithCovariance, "geometry_msgs", "TwistWithCovariance", [
    twist: nested::<Twist>(), covariance: base(FLOAT64).array(36),
]);

/// `nav_msgs/msg/Odometry`: pose in `header.frame_id`, twist in
/// `child_frame_id` (REP 105: over ground, not through the water).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Header (frame of the pose).
    pub header: Header,
    /// Frame of the twist (the body).
    pub child_frame_id: String,
    /// Pose.
    pub pose: PoseWithCovariance,
    /// Twist.
    pub twist: TwistWithCovariance,
}
ros_message!(Odometry, "nav_msgs", "Odometry", [
    header: nested::<Header>(), child_frame_id: STRING, pose: nested::<PoseWithCovariance>(),
    twist: nested::<TwistWithCovariance>(),
]);

/// `sensor_msgs/msg/NavSatStatus`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NavSatStatus {
    /// `STATUS_NO_FIX` (-1), `STATUS_FIX` (0), SBAS (1), GBAS (2).
    pub status: i8,
    /// Bit mask of the constellations used.
    pub service: u16,
}
ros_message!(NavSatStatus, "sensor_msgs", "NavSatStatus", [status: INT8, service: UINT16]);

impl NavSatStatus {
    /// No position.
    pub const STATUS_NO_FIX: i8 = -1;
    /// GPS service bit.
    pub const SERVICE_GPS: u16 = 1;
}

/// `sensor_msgs/msg/NavSatFix`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NavSatFix {
    /// Header (frame of the antenna).
    pub header: Header,
    /// Fix status.
    pub status: NavSatStatus,
    /// Degrees North, WGS84.
    pub latitude: f64,
    /// Degrees East, WGS84.
    pub longitude: f64,
    /// Metres above the ellipsoid.
    pub altitude: f64,
    /// ENU, row-major, m^2.
    pub position_covariance: [f64; 9],
    /// 0 unknown, 1 approximated, 2 diagonal known, 3 known.
    pub position_covariance_type: u8,
}
ros_message!(NavSatFix, "sensor_msgs", "NavSatFix", [
    header: nested::<Header>(), status: nested::<NavSatStatus>(), latitude: FLOAT64,
    longitude: FLOAT64, altitude: FLOAT64, position_covariance: base(FLOAT64).array(9),
    position_covariance_type: UINT8,
]);

/// `sensor_msgs/msg/Imu`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Imu {
    /// Header (frame of the sensor).
    pub header: Header,
    /// Orientation of the sensor frame in the world.
    pub orientation: Quaternion,
    /// Row-major; element 0 = -1 means no orientation estimate.
    pub orientation_covariance: [f64; 9],
    /// rad/s.
    pub angular_velocity: Vector3,
    /// Row-major.
    pub angular_velocity_covariance: [f64; 9],
    /// m/s^2.
    pub linear_acceleration: Vector3,
    /// Row-major.
    pub linear_acceleration_covariance: [f64; 9],
}
ros_message!(Imu, "sensor_msgs", "Imu", [
    header: nested::<Header>(), orientation: nested::<Quaternion>(),
    orientation_covariance: base(FLOAT64).array(9), angular_velocity: nested::<Vector3>(),
    angular_velocity_covariance: base(FLOAT64).array(9), linear_acceleration: nested::<Vector3>(),
    linear_acceleration_covariance: base(FLOAT64).array(9),
]);

/// `geometry_msgs/msg/QuaternionStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct QuaternionStamped {
    /// Header.
    pub header: Header,
    /// Orientation.
    pub quaternion: Quaternion,
}
ros_message!(QuaternionStamped, "geometry_msgs", "QuaternionStamped", [
    header: nested::<Header>(), quaternion: nested::<Quaternion>(),
]);
