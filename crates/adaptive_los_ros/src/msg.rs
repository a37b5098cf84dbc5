//! ROS 2 message types used by the project, as serde structs whose field
//! order and types match the `.msg` definitions, so RustDDS's CDR encoding
//! is wire-compatible with `rclpy`/`rclcpp`.
//!
//! `builtin_interfaces/Time` is `ros2-client`'s own
//! [`ros2_client::builtin_interfaces::Time`] (re-exported as [`Time`]).

use serde::{de::DeserializeOwned, Deserialize, Serialize};

pub use ros2_client::builtin_interfaces::Time;
use ros2_client::MessageTypeName;

use crate::type_description::{Described, TypeDescription};

/// A message type with its ROS name (`package/msg/Name`) and its REP-2016
/// description ([`Described`]), from which its type hash is computed.
pub trait RosMessage:
    Serialize + DeserializeOwned + Clone + Send + Sync + Described + 'static
{
    /// ROS package, e.g. `"std_msgs"`.
    const PACKAGE: &'static str;
    /// Type name, e.g. `"Float64"`.
    const NAME: &'static str;

    /// The type name for `ros2-client`'s topic creation.
    fn type_name() -> MessageTypeName {
        MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }

    /// `package/msg/Name`, as `ros2 topic info` prints it.
    fn ros_type_string() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }

    /// The REP-2016 type hash (`RIHS01_…`), from the description.
    fn type_hash() -> String {
        TypeDescription::of::<Self>().rihs01()
    }
}

/// A message: its package, name and fields in `.msg` order (`name: type`,
/// [`fields!`](crate::fields)).
macro_rules! ros_message {
    ($ty:ty, $pkg:literal, $name:literal, [$($fields:tt)*]) => {
        impl $crate::msg::RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
        impl ros2_client::Message for $ty {}
        described!($ty, concat!($pkg, "/msg/", $name), [$($fields)*]);
    };
}

/// A [`Described`] type, for a type that is not a [`RosMessage`] of ours.
macro_rules! described {
    ($ty:ty, $type_name:expr, [$($fields:tt)*]) => {
        impl $crate::type_description::Described for $ty {
            const TYPE_NAME: &'static str = $type_name;
            #[allow(unused_imports)]
            fn fields() -> Vec<$crate::type_description::Field> {
                use $crate::type_description::{base, nested, type_id::*};
                $crate::fields![$($fields)*]
            }
        }
    };
}

impl RosMessage for ros2_client::parameters::raw::ParameterEvent {
    const PACKAGE: &'static str = "rcl_interfaces";
    const NAME: &'static str = "ParameterEvent";
}

impl RosMessage for Time {
    const PACKAGE: &'static str = "builtin_interfaces";
    const NAME: &'static str = "Time";
}

mod rcl;
pub use rcl::{srv, RosoutLog};

/// Seconds (as `f64`) of a [`Time`].
pub fn time_to_secs(t: &Time) -> f64 {
    t.to_nanos() as f64 * 1e-9
}

/// A [`Time`] from seconds; rounds to the nearest nanosecond, saturating.
pub fn time_from_secs(secs: f64) -> Time {
    let nanos = (secs * 1e9).round();
    let nanos = if nanos.is_nan() {
        0
    } else {
        nanos.clamp(i64::MIN as f64, i64::MAX as f64) as i64
    };
    Time::from_nanos(nanos)
}

mod nav;
pub use nav::{
    Covariance6, Imu, NavSatFix, NavSatStatus, Odometry, PoseWithCovariance, QuaternionStamped,
    TwistWithCovariance,
};

// ---------------------------------------------------------------- std_msgs

/// `std_msgs/msg/Float64`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}
ros_message!(Float64, "std_msgs", "Float64", [data: FLOAT64]);

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Coordinate frame.
    pub frame_id: String,
}
ros_message!(Header, "std_msgs", "Header", [stamp: nested::<Time>(), frame_id: STRING]);

impl Default for Header {
    fn default() -> Self {
        Header {
            stamp: Time::ZERO,
            frame_id: String::new(),
        }
    }
}

impl Header {
    /// A header with this stamp and frame.
    pub fn new(stamp: Time, frame_id: impl Into<String>) -> Header {
        Header {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}

// ----------------------------------------------------------- geometry_msgs

/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
ros_message!(Point, "geometry_msgs", "Point", [x: FLOAT64, y: FLOAT64, z: FLOAT64]);

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
ros_message!(Vector3, "geometry_msgs", "Vector3", [x: FLOAT64, y: FLOAT64, z: FLOAT64]);

/// `geometry_msgs/msg/Quaternion`. The default is the identity (`w = 1`), as
/// in the `.msg` file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}
ros_message!(Quaternion, "geometry_msgs", "Quaternion", [
    x: FLOAT64, y: FLOAT64, z: FLOAT64, w: FLOAT64,
]);

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl Quaternion {
    /// Rotation by `yaw` radians about z.
    pub fn from_yaw(yaw: f64) -> Quaternion {
        let (s, c) = (0.5 * yaw).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// The yaw (rotation about z) of this orientation, in `(-pi, pi]`.
    pub fn yaw(&self) -> f64 {
        let siny = 2.0 * (self.w * self.z + self.x * self.y);
        let cosy = 1.0 - 2.0 * (self.y * self.y + self.z * self.z);
        siny.atan2(cosy)
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}
ros_message!(Pose, "geometry_msgs", "Pose", [
    position: nested::<Point>(), orientation: nested::<Quaternion>(),
]);

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Header.
    pub header: Header,
    /// Pose.
    pub pose: Pose,
}
ros_message!(PoseStamped, "geometry_msgs", "PoseStamped", [
    header: nested::<Header>(), pose: nested::<Pose>(),
]);

/// `geometry_msgs/msg/PointStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PointStamped {
    /// Header.
    pub header: Header,
    /// Point.
    pub point: Point,
}
ros_message!(PointStamped, "geometry_msgs", "PointStamped", [
    header: nested::<Header>(), point: nested::<Point>(),
]);

/// `geometry_msgs/msg/Vector3Stamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3Stamped {
    /// Header.
    pub header: Header,
    /// Vector.
    pub vector: Vector3,
}
ros_message!(Vector3Stamped, "geometry_msgs", "Vector3Stamped", [
    header: nested::<Header>(), vector: nested::<Vector3>(),
]);

/// `geometry_msgs/msg/Twist`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity.
    pub linear: Vector3,
    /// Angular velocity.
    pub angular: Vector3,
}
ros_message!(Twist, "geometry_msgs", "Twist", [
    linear: nested::<Vector3>(), angular: nested::<Vector3>(),
]);

/// `geometry_msgs/msg/TwistStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Header.
    pub header: Header,
    /// Twist.
    pub twist: Twist,
}
ros_message!(TwistStamped, "geometry_msgs", "TwistStamped", [
    header: nested::<Header>(), twist: nested::<Twist>(),
]);

// ---------------------------------------------------------------- nav_msgs

/// `nav_msgs/msg/Path`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// Header.
    pub header: Header,
    /// Poses along the path.
    pub poses: Vec<PoseStamped>,
}
ros_message!(Path, "nav_msgs", "Path", [
    header: nested::<Header>(), poses: nested::<PoseStamped>().sequence(),
]);

// -------------------------------------------------------- diagnostic_msgs

/// `diagnostic_msgs/msg/KeyValue`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}
ros_message!(KeyValue, "diagnostic_msgs", "KeyValue", [key: STRING, value: STRING]);

impl KeyValue {
    /// A key/value pair.
    pub fn new(key: impl Into<String>, value: impl ToString) -> KeyValue {
        KeyValue {
            key: key.into(),
            value: value.to_string(),
        }
    }
}

/// `diagnostic_msgs/msg/DiagnosticStatus`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// One of [`DiagnosticStatus::OK`], `WARN`, `ERROR`, `STALE` (a `byte`).
    pub level: u8,
    /// Name of the component.
    pub name: String,
    /// Human-readable status.
    pub message: String,
    /// Hardware id.
    pub hardware_id: String,
    /// Extra values.
    pub values: Vec<KeyValue>,
}
ros_message!(DiagnosticStatus, "diagnostic_msgs", "DiagnosticStatus", [
    level: BYTE, name: STRING, message: STRING, hardware_id: STRING,
    values: nested::<KeyValue>().sequence(),
]);

impl DiagnosticStatus {
    /// Level OK.
    pub const OK: u8 = 0;
    /// Level WARN.
    pub const WARN: u8 = 1;
    /// Level ERROR.
    pub const ERROR: u8 = 2;
    /// Level STALE.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Header.
    pub header: Header,
    /// Statuses.
    pub status: Vec<DiagnosticStatus>,
}
ros_message!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray", [
    header: nested::<Header>(), status: nested::<DiagnosticStatus>().sequence(),
]);

// ------------------------------------------------------------ rosgraph_msgs

/// `rosgraph_msgs/msg/Clock`: what real ROS publishes on `/clock`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clock {
    /// The simulation time.
    pub clock: Time,
}
ros_message!(Clock, "rosgraph_msgs", "Clock", [clock: nested::<Time>()]);

// ---------------------------------------------------------- lifecycle_msgs

/// `lifecycle_msgs/msg/State`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct LifecycleState {
    /// `PRIMARY_STATE_*` or `TRANSITION_STATE_*`.
    pub id: u8,
    /// Lower-case name (`inactive`).
    pub label: String,
}
ros_message!(LifecycleState, "lifecycle_msgs", "State", [id: UINT8, label: STRING]);

/// `lifecycle_msgs/msg/Transition`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct LifecycleTransition {
    /// `TRANSITION_*`.
    pub id: u8,
    /// Name (`configure`); when not empty, `change_state` looks it up by it.
    pub label: String,
}
ros_message!(LifecycleTransition, "lifecycle_msgs", "Transition", [id: UINT8, label: STRING]);

/// `lifecycle_msgs/msg/TransitionDescription`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TransitionDescription {
    /// The transition.
    pub transition: LifecycleTransition,
    /// Where it starts.
    pub start_state: LifecycleState,
    /// Where it leads.
    pub goal_state: LifecycleState,
}
ros_message!(TransitionDescription, "lifecycle_msgs", "TransitionDescription", [
    transition: nested::<LifecycleTransition>(), start_state: nested::<LifecycleState>(),
    goal_state: nested::<LifecycleState>(),
]);

/// `lifecycle_msgs/msg/TransitionEvent`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TransitionEvent {
    /// Node time of the transition, ns.
    pub timestamp: u64,
    /// The transition.
    pub transition: LifecycleTransition,
    /// State before.
    pub start_state: LifecycleState,
    /// State after.
    pub goal_state: LifecycleState,
}
ros_message!(TransitionEvent, "lifecycle_msgs", "TransitionEvent", [
    timestamp: UINT64, transition: nested::<LifecycleTransition>(),
    start_state: nested::<LifecycleState>(), goal_state: nested::<LifecycleState>(),
]);

/// The request of a service without fields: IDL needs one member, and
/// rosidl adds `uint8 structure_needs_at_least_one_member`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EmptyRequest {
    /// Always 0.
    pub structure_needs_at_least_one_member: u8,
}
impl ros2_client::Message for EmptyRequest {}

/// `lifecycle_msgs/srv/ChangeState` request.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ChangeStateRequest {
    /// By id, or by label when the label is not empty.
    pub transition: LifecycleTransition,
}
impl ros2_client::Message for ChangeStateRequest {}

/// `lifecycle_msgs/srv/ChangeState` response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ChangeStateResponse {
    /// The transition ran and its callback succeeded.
    pub success: bool,
}
impl ros2_client::Message for ChangeStateResponse {}

/// `lifecycle_msgs/srv/GetState` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetStateResponse {
    /// The state now.
    pub current_state: LifecycleState,
}
impl ros2_client::Message for GetStateResponse {}

/// `lifecycle_msgs/srv/GetAvailableStates` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetAvailableStatesResponse {
    /// Every state of the machine.
    pub available_states: Vec<LifecycleState>,
}
impl ros2_client::Message for GetAvailableStatesResponse {}

/// `lifecycle_msgs/srv/GetAvailableTransitions` response (also of
/// `get_transition_graph`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetAvailableTransitionsResponse {
    /// The transitions.
    pub available_transitions: Vec<TransitionDescription>,
}
impl ros2_client::Message for GetAvailableTransitionsResponse {}

/// The description of every message type the nodes publish or take, by
/// `package/msg/Name` (what `examples/type_hashes.rs` prints).
pub fn all_descriptions() -> Vec<(String, TypeDescription)> {
    fn d<M: RosMessage>() -> (String, TypeDescription) {
        (M::ros_type_string(), TypeDescription::of::<M>())
    }
    vec![
        d::<Float64>(),
        d::<Header>(),
        d::<Time>(),
        d::<Point>(),
        d::<Vector3>(),
        d::<Quaternion>(),
        d::<Pose>(),
        d::<PoseStamped>(),
        d::<PointStamped>(),
        d::<Vector3Stamped>(),
        d::<Twist>(),
        d::<TwistStamped>(),
        d::<PoseWithCovariance>(),
        d::<TwistWithCovariance>(),
        d::<QuaternionStamped>(),
        d::<Path>(),
        d::<Odometry>(),
        d::<KeyValue>(),
        d::<DiagnosticStatus>(),
        d::<DiagnosticArray>(),
        d::<Clock>(),
        d::<LifecycleState>(),
        d::<LifecycleTransition>(),
        d::<TransitionDescription>(),
        d::<TransitionEvent>(),
        d::<NavSatStatus>(),
        d::<NavSatFix>(),
        d::<Imu>(),
        d::<ros2_client::parameters::raw::ParameterEvent>(),
        d::<RosoutLog>(),
    ]
}

#[cfg(test)]
mod tests {
    use byteorder::LittleEndian;
    use rustdds::cdr_encoding;

    use super::*;

    fn cdr<T: Serialize>(v: &T) -> Vec<u8> {
        cdr_encoding::to_vec::<T, LittleEndian>(v).unwrap()
    }

    fn round_trip<T: RosMessage + PartialEq + std::fmt::Debug>(v: T) {
        let bytes = cdr(&v);
        let (back, used): (T, usize) = cdr_encoding::from_bytes::<T, LittleEndian>(&bytes).unwrap();
        assert_eq!(used, bytes.len());
        assert_eq!(back, v);
    }

    #[test]
    fn type_names() {
        assert_eq!(
            Float64::type_name().dds_msg_type(),
            "std_msgs::msg::dds_::Float64_"
        );
        assert_eq!(
            PointStamped::type_name().dds_msg_type(),
            "geometry_msgs::msg::dds_::PointStamped_"
        );
        assert_eq!(Clock::ros_type_string(), "rosgraph_msgs/msg/Clock");
        assert_eq!(
            DiagnosticArray::ros_type_string(),
            "diagnostic_msgs/msg/DiagnosticArray"
        );
        assert_eq!(Path::ros_type_string(), "nav_msgs/msg/Path");
        assert_eq!(Time::ros_type_string(), "builtin_interfaces/msg/Time");
    }

    #[test]
    fn point_stamped_wire_layout() {
        // Hand-computed CDR (little endian, offsets from the payload start):
        // sec i32, nanosec u32, frame_id (u32 length incl. NUL, bytes, NUL),
        // padding to 8, then three f64.
        let m = PointStamped {
            header: Header::new(Time::new(5, 7), "map"),
            point: Point {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
        };
        let mut expected = Vec::new();
        expected.extend(5i32.to_le_bytes());
        expected.extend(7u32.to_le_bytes());
        expected.extend(4u32.to_le_bytes());
        expected.extend(b"map\0");
        expected.extend([0u8; 0]); // offset 16: already 8-aligned
        for v in [1.0f64, 2.0, 3.0] {
            expected.extend(v.to_le_bytes());
        }
        assert_eq!(cdr(&m), expected);

        let m2 = PointStamped {
            header: Header::new(Time::new(5, 7), "odom"),
            ..m
        };
        let bytes = cdr(&m2);
        // "odom\0" is 5 bytes: 12 + 4 + 5 = 21, padded to 24 for the f64s.
        assert_eq!(bytes.len(), 24 + 24);
        assert_eq!(&bytes[21..24], &[0, 0, 0]);
    }

    #[test]
    fn diagnostic_level_is_one_byte() {
        let s = DiagnosticStatus {
            level: DiagnosticStatus::ERROR,
            ..Default::default()
        };
        let bytes = cdr(&s);
        assert_eq!(bytes[0], 2);
        // level, then 3 pad bytes and an empty string (length 1, "\0").
        assert_eq!(&bytes[1..4], &[0, 0, 0]);
        assert_eq!(&bytes[4..8], &1u32.to_le_bytes());
    }

    #[test]
    fn round_trips() {
        round_trip(Float64 { data: -1.5 });
        round_trip(Clock {
            clock: Time::new(100, 5),
        });
        round_trip(Path {
            header: Header::new(Time::new(1, 2), "map"),
            poses: vec![
                PoseStamped {
                    header: Header::new(Time::new(1, 3), "map"),
                    pose: Pose {
                        position: Point {
                            x: 1.0,
                            y: 2.0,
                            z: 0.0
                        },
                        orientation: Quaternion::from_yaw(0.5),
                    },
                };
                3
            ],
        });
        round_trip(DiagnosticArray {
            header: Header::default(),
            status: vec![DiagnosticStatus {
                level: DiagnosticStatus::WARN,
                name: "guidance".into(),
                message: "drift".into(),
                hardware_id: "sim".into(),
                values: vec![KeyValue::new("k", 1.5)],
            }],
        });
        round_trip(TwistStamped::default());
        round_trip(Vector3Stamped::default());
    }

    #[test]
    fn quaternion_yaw() {
        assert_eq!(Quaternion::default(), Quaternion::from_yaw(0.0));
        for yaw in [-3.0, -1.0, 0.0, 0.3, 1.5, 3.1] {
            assert!((Quaternion::from_yaw(yaw).yaw() - yaw).abs() < 1e-12);
        }
    }

    #[test]
    fn seconds() {
        assert_eq!(time_from_secs(1.5), Time::new(1, 500_000_000));
        assert!((time_to_secs(&Time::new(2, 250_000_000)) - 2.25).abs() < 1e-12);
        assert_eq!(time_from_secs(f64::NAN), Time::ZERO);
    }
}
