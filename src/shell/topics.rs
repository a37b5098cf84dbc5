//! Every topic and service of both nodes, with its type, direction and QoS:
//! the event loops create their endpoints under these names, `--help` lists
//! them, and `msg_config/topics.yaml` says the same (a test keeps it so).

use adaptive_los_ros::{Publisher, Subscription};

use adaptive_los_ros::msg::RosMessage;
use adaptive_los_ros::qos::{self, QosProfile};
use adaptive_los_ros::{RosError, RosNode};

/// Whether a node subscribes to a topic or publishes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Subscribed.
    In,
    /// Published.
    Out,
}

/// One topic of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicSpec {
    /// Name, relative to the namespace unless absolute.
    pub name: &'static str,
    /// `package/msg/Type`.
    pub type_name: &'static str,
    /// In or out.
    pub direction: Direction,
    /// Its QoS.
    pub qos: TopicQos,
    /// What it carries, in a few words.
    pub note: &'static str,
}

const fn topic(
    name: &'static str,
    type_name: &'static str,
    direction: Direction,
    qos: TopicQos,
    note: &'static str,
) -> TopicSpec {
    TopicSpec {
        name,
        type_name,
        direction,
        qos,
        note,
    }
}

/// The three QoS profiles of the product's topics (see [`adaptive_los_ros::qos`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopicQos {
    /// Best-effort keep-last 10 (subscriptions: match every publisher).
    BestEffort,
    /// Reliable volatile keep-last 10 (publishers, as rclpy's default).
    Reliable,
    /// Reliable transient-local keep-last 1 ("latched").
    Latched,
    /// A command that must not be lost: reliable volatile (matches rclpy's
    /// default publisher), and reliable transient-local once a latched
    /// writer is discovered (picks up one published earlier).
    Command,
}

impl TopicQos {
    /// The name `msg_config/topics.yaml` uses.
    pub fn label(self) -> &'static str {
        match self {
            BestEffort => "best_effort",
            Reliable => "reliable",
            Latched => "reliable_transient_local",
            Command => "reliable+reliable_transient_local",
        }
    }

    /// The profile of an endpoint of this kind.
    pub fn profile(self, direction: Direction) -> QosProfile {
        match (self, direction) {
            (BestEffort, In) => qos::subscription(),
            (BestEffort, Out) => qos::subscription(),
            (Reliable, _) => qos::publisher(),
            (Latched, In) => qos::latched_subscription(),
            (Latched, Out) => qos::latched_publisher(),
            // The volatile one; the shell adds the transient-local one when a
            // latched writer appears.
            (Command, _) => qos::publisher(),
        }
    }
}

use Direction::{In, Out};
use TopicQos::{BestEffort, Command, Latched, Reliable};

/// `nav/position`: one guidance step per message.
pub const POSITION: TopicSpec = topic(
    "nav/position",
    "geometry_msgs/msg/PointStamped",
    In,
    BestEffort,
    "pose_input split: frame per frame_id (ned: x North; map: x East); one step per message, dt from the stamps",
);
/// `nav/heading`.
pub const HEADING: TopicSpec = topic(
    "nav/heading",
    "std_msgs/msg/Float64",
    In,
    BestEffort,
    "psi (rad, clockwise from North); pose_input split",
);
/// `nav/odometry`.
pub const ODOMETRY: TopicSpec = topic(
    "nav/odometry",
    "nav_msgs/msg/Odometry",
    In,
    BestEffort,
    "pose_input odometry: position and heading (frame per frame_id); the twist (over ground) is not used",
);
/// `nav/fix`.
pub const FIX: TopicSpec = topic(
    "nav/fix",
    "sensor_msgs/msg/NavSatFix",
    In,
    BestEffort,
    "pose_input navsatfix: one guidance step per fix, about the datum; NO_FIX dropped",
);
/// `nav/imu`.
pub const IMU: TopicSpec = topic(
    "nav/imu",
    "sensor_msgs/msg/Imu",
    In,
    BestEffort,
    "pose_input navsatfix: heading from the orientation (ENU unless the frame ends in _frd)",
);
/// `nav/relative_velocity`.
pub const RELATIVE_VELOCITY: TopicSpec = topic(
    "nav/relative_velocity",
    "geometry_msgs/msg/TwistStamped",
    In,
    BestEffort,
    "through the water (never over ground): linear.x forward, linear.y (FRD starboard, FLU port) m/s",
);
/// `guidance/path`.
pub const PATH: TopicSpec = topic(
    "guidance/path",
    "nav_msgs/msg/Path",
    In,
    Command,
    "replaces the waypoints; frame per frame_id (map: ENU); a latched path is picked up at start",
);
/// `guidance/path_status`.
pub const PATH_STATUS: TopicSpec = topic(
    "guidance/path_status",
    "diagnostic_msgs/msg/DiagnosticStatus",
    Out,
    Latched,
    "the latest path accepted (level OK) or rejected (ERROR), with its stamp",
);
/// `guidance/heading_ref_stamped`.
pub const HEADING_REF_STAMPED: TopicSpec = topic(
    "guidance/heading_ref_stamped",
    "geometry_msgs/msg/QuaternionStamped",
    Out,
    Reliable,
    "psi_d as a yaw quaternion in output_frame, stamped with the position it answers",
);
/// `guidance/surge_ref_stamped`.
pub const SURGE_REF_STAMPED: TopicSpec = topic(
    "guidance/surge_ref_stamped",
    "geometry_msgs/msg/TwistStamped",
    Out,
    Reliable,
    "u_rd as linear.x through the water, stamped with the position it answers",
);
/// `guidance/heading_ref`.
pub const HEADING_REF: TopicSpec = topic(
    "guidance/heading_ref",
    "std_msgs/msg/Float64",
    Out,
    Reliable,
    "psi_d (rad), eq. (15); NED heading, or ENU yaw with output_frame enu",
);
/// `guidance/surge_ref`.
pub const SURGE_REF: TopicSpec = topic(
    "guidance/surge_ref",
    "std_msgs/msg/Float64",
    Out,
    Reliable,
    "u_rd (m/s), eq. (37)",
);
/// `guidance/current/speed`.
pub const CURRENT_SPEED: TopicSpec = topic(
    "guidance/current/speed",
    "std_msgs/msg/Float64",
    Out,
    Latched,
    "Uc_hat (m/s), eq. (44)",
);
/// `guidance/current/direction`.
pub const CURRENT_DIRECTION: TopicSpec = topic(
    "guidance/current/direction",
    "std_msgs/msg/Float64",
    Out,
    Latched,
    "beta_c_hat (rad, flowing toward), eq. (45), in output_frame",
);
/// `guidance/current/velocity`.
pub const CURRENT_VELOCITY: TopicSpec = topic(
    "guidance/current/velocity",
    "geometry_msgs/msg/Vector3Stamped",
    Out,
    Latched,
    "Vc_hat (m/s) in output_frame (ned: x North; enu: x East), stamped",
);
/// `guidance/current/status`.
pub const CURRENT_STATUS: TopicSpec = topic(
    "guidance/current/status",
    "diagnostic_msgs/msg/DiagnosticStatus",
    Out,
    Latched,
    "the estimate's status (converging, converged, held, invalid), uncertainty and reason",
);
/// `guidance/tracking_error`.
pub const TRACKING_ERROR: TopicSpec = topic(
    "guidance/tracking_error",
    "geometry_msgs/msg/Vector3Stamped",
    Out,
    Reliable,
    "x xe, y ye (m), eqs. (9)-(10); ye to starboard (ned) or to port (enu)",
);
/// `/diagnostics`.
pub const DIAGNOSTICS: TopicSpec = topic(
    "/diagnostics",
    "diagnostic_msgs/msg/DiagnosticArray",
    Out,
    Reliable,
    "1 Hz: level, message, every internal value",
);
/// `/clock`, read with `use_sim_time`.
pub const CLOCK_IN: TopicSpec = topic(
    "/clock",
    "rosgraph_msgs/msg/Clock",
    In,
    BestEffort,
    "only while use_sim_time is true",
);
/// `/rosout`.
pub const ROSOUT: TopicSpec = topic(
    "/rosout",
    "rcl_interfaces/msg/Log",
    Out,
    Reliable,
    "log lines, logger <namespace>.<node>",
);
/// `/parameter_events`.
pub const PARAMETER_EVENTS: TopicSpec = topic(
    "/parameter_events",
    "rcl_interfaces/msg/ParameterEvent",
    Out,
    Reliable,
    "every accepted parameter change",
);
/// `~/transition_event`.
pub const TRANSITION_EVENT: TopicSpec = topic(
    "~/transition_event",
    "lifecycle_msgs/msg/TransitionEvent",
    Out,
    Reliable,
    "every lifecycle transition",
);

/// The sim's `nav/position`.
pub const SIM_POSITION: TopicSpec = topic(
    "nav/position",
    "geometry_msgs/msg/PointStamped",
    Out,
    Reliable,
    "x North, y East (m), stamped with simulated time",
);
/// The sim's `nav/heading`.
pub const SIM_HEADING: TopicSpec = topic(
    "nav/heading",
    "std_msgs/msg/Float64",
    Out,
    Reliable,
    "psi (rad)",
);
/// The sim's `nav/relative_velocity`.
pub const SIM_RELATIVE_VELOCITY: TopicSpec = topic(
    "nav/relative_velocity",
    "geometry_msgs/msg/TwistStamped",
    Out,
    Reliable,
    "ur, vr (m/s), r (rad/s) through the water, frame base_link_frd (x forward, y starboard)",
);
/// The sim's `nav/odometry`.
pub const SIM_ODOMETRY: TopicSpec = topic(
    "nav/odometry",
    "nav_msgs/msg/Odometry",
    Out,
    Reliable,
    "with publish_odometry: REP 105 pose in map (ENU), twist over ground in base_link (FLU)",
);
/// `sim/current_truth`.
pub const CURRENT_TRUTH: TopicSpec = topic(
    "sim/current_truth",
    "geometry_msgs/msg/Vector3Stamped",
    Out,
    Latched,
    "the true current (m/s, NED)",
);
/// The sim's `guidance/heading_ref`.
pub const SIM_HEADING_REF: TopicSpec = topic(
    "guidance/heading_ref",
    "std_msgs/msg/Float64",
    In,
    BestEffort,
    "psi_d (rad)",
);
/// The sim's `guidance/surge_ref`.
pub const SIM_SURGE_REF: TopicSpec = topic(
    "guidance/surge_ref",
    "std_msgs/msg/Float64",
    In,
    BestEffort,
    "u_rd (m/s)",
);
/// `/clock`, published by the sim.
pub const CLOCK_OUT: TopicSpec = topic(
    "/clock",
    "rosgraph_msgs/msg/Clock",
    Out,
    Reliable,
    "when time_scale != 1 or publish_clock",
);

/// Every topic of the guidance node.
pub const GUIDANCE: &[TopicSpec] = &[
    POSITION,
    HEADING,
    ODOMETRY,
    FIX,
    IMU,
    RELATIVE_VELOCITY,
    PATH,
    CLOCK_IN,
    HEADING_REF,
    SURGE_REF,
    HEADING_REF_STAMPED,
    SURGE_REF_STAMPED,
    PATH_STATUS,
    CURRENT_SPEED,
    CURRENT_DIRECTION,
    CURRENT_VELOCITY,
    CURRENT_STATUS,
    TRACKING_ERROR,
    DIAGNOSTICS,
    TRANSITION_EVENT,
    PARAMETER_EVENTS,
    ROSOUT,
];

/// Every topic of the sim node.
pub const VESSEL_SIM: &[TopicSpec] = &[
    SIM_HEADING_REF,
    SIM_SURGE_REF,
    SIM_POSITION,
    SIM_HEADING,
    SIM_RELATIVE_VELOCITY,
    SIM_ODOMETRY,
    CURRENT_TRUTH,
    CLOCK_OUT,
    PARAMETER_EVENTS,
    ROSOUT,
];

/// The `--help` lines of `topics`.
pub fn help(topics: &[TopicSpec]) -> String {
    let mut out = String::new();
    for t in topics {
        let dir = match t.direction {
            In => "in ",
            Out => "out",
        };
        out.push_str(&format!(
            "  {dir} {:<28} {:<37} {}\n      {}\n",
            t.name,
            t.type_name,
            t.qos.label(),
            t.note
        ));
    }
    out
}

/// A subscription to `topic` with its QoS.
///
/// # Errors
/// The middleware cannot create it.
pub fn subscribe<M: RosMessage>(
    node: &mut RosNode,
    topic: TopicSpec,
) -> Result<Subscription<M>, RosError> {
    debug_assert_eq!(topic.direction, In);
    node.create_subscription(topic.name, topic.qos.profile(In))
}

/// A publisher of `topic` with its QoS.
///
/// # Errors
/// The middleware cannot create it.
pub fn advertise<M: RosMessage>(
    node: &mut RosNode,
    topic: TopicSpec,
) -> Result<Publisher<M>, RosError> {
    debug_assert_eq!(topic.direction, Out);
    node.create_publisher(topic.name, topic.qos.profile(Out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `msg_config/topics.yaml` lists exactly the topics of the tables,
    /// with the same types and QoS.
    #[test]
    fn topics_yaml_says_what_the_tables_say() {
        let text = include_str!("../../msg_config/topics.yaml");
        let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(text).unwrap();
        for (node, table) in [("guidance_node", GUIDANCE), ("vessel_sim_node", VESSEL_SIM)] {
            let mut listed = 0;
            for (key, direction) in [("subscribes", In), ("publishes", Out)] {
                let section = doc[node][key].as_mapping().unwrap();
                listed += section.len();
                for (name, entry) in section {
                    let name = name.as_str().unwrap();
                    let t = table
                        .iter()
                        .find(|t| t.name == name && t.direction == direction)
                        .unwrap_or_else(|| panic!("{node} {key} {name}: not in the table"));
                    assert_eq!(entry["type"].as_str(), Some(t.type_name), "{node} {name}");
                    assert_eq!(entry["qos"].as_str(), Some(t.qos.label()), "{node} {name}");
                }
            }
            assert_eq!(
                listed,
                table.len(),
                "{node}: the table has topics the file lacks"
            );
        }
    }
}
