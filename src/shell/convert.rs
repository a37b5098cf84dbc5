//! Message conversion at the edge, both ways: ROS messages into the node
//! logic's inputs (and fed to it), the logic's report into
//! `diagnostic_msgs`. The event loops and the message fuzz tests use the
//! same functions.

use adaptive_los_core::{AnyOutput, PointNed};

use crate::node::guidance::{GuidanceNode, NoStep, RelativeVelocity};
use crate::node::Report;
use crate::ros::msg::{
    time_to_secs, DiagnosticArray, DiagnosticStatus, Float64, Header, KeyValue, Path, PointStamped,
    Time, TwistStamped,
};

/// The stamp (s) and NED position (x North, y East) of a
/// `geometry_msgs/PointStamped` on `nav/position`.
pub fn position(msg: &PointStamped) -> (f64, PointNed) {
    (
        time_to_secs(&msg.header.stamp),
        PointNed::new(msg.point.x, msg.point.y),
    )
}

/// The relative velocity (linear.x ur, linear.y vr, body x forward, y
/// starboard) of a `geometry_msgs/TwistStamped` on `nav/relative_velocity`.
pub fn relative_velocity(msg: &TwistStamped) -> RelativeVelocity {
    RelativeVelocity {
        ur_m_s: msg.twist.linear.x,
        vr_m_s: msg.twist.linear.y,
    }
}

/// The waypoints of a `nav_msgs/Path` (poses' position.x North, .y East)
/// as the flat `[n0, e0, n1, e1, ...]` list of the `waypoints` parameter.
pub fn path_waypoints(msg: &Path) -> Vec<f64> {
    msg.poses
        .iter()
        .flat_map(|p| [p.pose.position.x, p.pose.position.y])
        .collect()
}

/// A position message fed to the node: one guidance step.
///
/// # Errors
/// As [`GuidanceNode::on_position`].
pub fn feed_position(
    node: &mut GuidanceNode,
    msg: &PointStamped,
    now_s: f64,
) -> Result<AnyOutput, NoStep> {
    let (stamp_s, position_ned) = position(msg);
    node.on_position(stamp_s, position_ned, now_s)
}

/// A heading message (`std_msgs/Float64`, psi in rad) fed to the node.
///
/// # Errors
/// As [`GuidanceNode::on_heading`].
pub fn feed_heading(node: &mut GuidanceNode, msg: &Float64, now_s: f64) -> Result<(), NoStep> {
    node.on_heading(msg.data, now_s)
}

/// A relative-velocity message fed to the node.
///
/// # Errors
/// As [`GuidanceNode::on_velocity`].
pub fn feed_velocity(
    node: &mut GuidanceNode,
    msg: &TwistStamped,
    now_s: f64,
) -> Result<(), NoStep> {
    node.on_velocity(relative_velocity(msg), now_s)
}

/// A diagnostics report as the one status of a `diagnostic_msgs/DiagnosticArray`.
pub fn diagnostic_array(name: &str, report: &Report, stamp: Time) -> DiagnosticArray {
    DiagnosticArray {
        header: Header::new(stamp, ""),
        status: vec![DiagnosticStatus {
            level: report.level as u8,
            name: name.to_string(),
            message: report.message.clone(),
            hardware_id: String::new(),
            values: report
                .values
                .iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v))
                .collect(),
        }],
    }
}
