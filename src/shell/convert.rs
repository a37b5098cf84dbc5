//! Message conversion at the edge, both ways: ROS messages into the node
//! logic's inputs (and fed to it), the logic's report into
//! `diagnostic_msgs`. The event loops and the message fuzz tests use the
//! same functions.

use adaptive_los_core::{AnyOutput, PointNed};

use adaptive_los_logic::frames::{quaternion_of_heading, BodyFrame, WorldFrame};
use adaptive_los_logic::guidance::estimate::EstimateReport;
use adaptive_los_logic::guidance::{GeoFix, GuidanceLogic, Input, NoStep, RelativeVelocity};
use adaptive_los_logic::Report;
use adaptive_los_ros::msg::{
    time_to_secs, DiagnosticArray, DiagnosticStatus, Float64, Header, Imu, KeyValue, NavSatFix,
    NavSatStatus, Odometry, Path, PointStamped, Quaternion, QuaternionStamped, Time, Twist,
    TwistStamped, Vector3, Vector3Stamped,
};

/// The stamp (s) and NED position of a `geometry_msgs/PointStamped` on
/// `nav/position`, its frame read from `frame_id` (`default` if empty).
pub fn position(msg: &PointStamped, default: WorldFrame) -> (f64, PointNed) {
    let world = WorldFrame::of(&msg.header.frame_id, default);
    (
        time_to_secs(&msg.header.stamp),
        world.point_to_ned(msg.point.x, msg.point.y),
    )
}

/// The relative velocity (FRD: ur forward, vr starboard) of a
/// `geometry_msgs/TwistStamped` on `nav/relative_velocity`, its body frame
/// read from `frame_id` (`default` if empty).
pub fn relative_velocity(msg: &TwistStamped, default: BodyFrame) -> RelativeVelocity {
    let body = BodyFrame::of(&msg.header.frame_id, default);
    let (ur_m_s, vr_m_s) = body.velocity_to_frd(msg.twist.linear.x, msg.twist.linear.y);
    RelativeVelocity { ur_m_s, vr_m_s }
}

/// The waypoints of a `nav_msgs/Path` as the flat NED `[n0, e0, n1, e1,
/// ...]` list of the `waypoints` parameter. Each pose's frame is its own
/// `frame_id`, else the path's, else `default`.
pub fn path_waypoints(msg: &Path, default: WorldFrame) -> Vec<f64> {
    let path_world = WorldFrame::of(&msg.header.frame_id, default);
    msg.poses
        .iter()
        .flat_map(|p| {
            let w = WorldFrame::of(&p.header.frame_id, path_world);
            let q = w.point_to_ned(p.pose.position.x, p.pose.position.y);
            [q.x, q.y]
        })
        .collect()
}

/// The frame defaults of the node's configuration in force.
fn defaults(node: &GuidanceLogic) -> (WorldFrame, BodyFrame) {
    let c = node.config();
    (c.default_world_frame, c.default_body_frame)
}

/// A position message fed to the node: one guidance step.
///
/// # Errors
/// As [`GuidanceLogic::on_position`].
pub fn feed_position(
    node: &mut GuidanceLogic,
    msg: &PointStamped,
    now_s: f64,
) -> Result<AnyOutput, NoStep> {
    let (stamp_s, position_ned) = position(msg, defaults(node).0);
    node.on_position(stamp_s, position_ned, now_s)
}

/// A heading message (`std_msgs/Float64`, psi in rad) fed to the node.
///
/// # Errors
/// As [`GuidanceLogic::on_heading`].
pub fn feed_heading(node: &mut GuidanceLogic, msg: &Float64, now_s: f64) -> Result<(), NoStep> {
    node.on_heading(msg.data, now_s)?;
    node.on_input_stamp(Input::Heading, None);
    Ok(())
}

/// A relative-velocity message fed to the node.
///
/// # Errors
/// As [`GuidanceLogic::on_velocity`].
pub fn feed_velocity(
    node: &mut GuidanceLogic,
    msg: &TwistStamped,
    now_s: f64,
) -> Result<(), NoStep> {
    let v = relative_velocity(msg, defaults(node).1);
    node.on_velocity(v, now_s)?;
    node.on_input_stamp(
        Input::RelativeVelocity,
        Some(time_to_secs(&msg.header.stamp)),
    );
    Ok(())
}

/// A `nav_msgs/Odometry` fed to the node: its orientation as the heading,
/// then its position as one guidance step (no step when the orientation
/// gives no heading). The twist is over ground and is not used.
///
/// # Errors
/// As [`GuidanceLogic::on_orientation`] and [`GuidanceLogic::on_position`].
pub fn feed_odometry(
    node: &mut GuidanceLogic,
    msg: &Odometry,
    now_s: f64,
) -> Result<AnyOutput, NoStep> {
    let world = WorldFrame::of(&msg.header.frame_id, defaults(node).0);
    let pose = &msg.pose.pose;
    let o = pose.orientation;
    node.on_orientation(world, [o.x, o.y, o.z, o.w], now_s)?;
    let stamp_s = time_to_secs(&msg.header.stamp);
    node.on_input_stamp(Input::Heading, Some(stamp_s));
    let p = world.point_to_ned(pose.position.x, pose.position.y);
    node.on_position(stamp_s, p, now_s)
}

/// A `sensor_msgs/NavSatFix` fed to the node: one guidance step.
///
/// # Errors
/// As [`GuidanceLogic::on_fix`].
pub fn feed_fix(
    node: &mut GuidanceLogic,
    msg: &NavSatFix,
    now_s: f64,
) -> Result<AnyOutput, NoStep> {
    node.on_fix(
        GeoFix {
            stamp_s: time_to_secs(&msg.header.stamp),
            has_fix: msg.status.status != NavSatStatus::STATUS_NO_FIX,
            latitude_deg: msg.latitude,
            longitude_deg: msg.longitude,
            covariance_finite: msg.position_covariance.iter().all(|v| v.is_finite()),
        },
        now_s,
    )
}

/// A `sensor_msgs/Imu` fed to the node as the heading. Its orientation is
/// relative to ENU for a body frame per REP 103 (`imu_link`), to NED for
/// one ending in `_frd`.
///
/// # Errors
/// As [`GuidanceLogic::on_orientation`]; an IMU without an orientation
/// estimate (`orientation_covariance[0] = -1`) is dropped.
pub fn feed_imu(node: &mut GuidanceLogic, msg: &Imu, now_s: f64) -> Result<(), NoStep> {
    if msg.orientation_covariance[0] == -1.0 {
        return Err(node.on_missing_orientation());
    }
    let body = BodyFrame::of(&msg.header.frame_id, defaults(node).1);
    let o = msg.orientation;
    node.on_orientation(body.implied_world(), [o.x, o.y, o.z, o.w], now_s)?;
    node.on_input_stamp(Input::Heading, Some(time_to_secs(&msg.header.stamp)));
    Ok(())
}

/// One guidance output in the configured output frame, as messages.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputMessages {
    /// psi_d: NED heading, or REP 103 yaw for ENU.
    pub heading_ref: Float64,
    /// u_rd.
    pub surge_ref: Float64,
    /// psi_d as an orientation, stamped.
    pub heading_ref_stamped: QuaternionStamped,
    /// u_rd as a body velocity, stamped.
    pub surge_ref_stamped: TwistStamped,
    /// Speed, direction (flowing toward, in the frame's angle convention)
    /// and velocity of the current estimate, if the law has one.
    pub current: Option<(Float64, Float64, Vector3Stamped)>,
    /// xe, ye (ye to port in ENU).
    pub tracking_error: Vector3Stamped,
}

/// The messages of one output: angles and vectors in `frame`, stamped
/// `stamp`, world frame name `world_id`, body frame name `body_id`.
pub fn output_messages(
    out: &AnyOutput,
    frame: WorldFrame,
    stamp: Time,
    world_id: &str,
    body_id: &str,
) -> OutputMessages {
    let world = Header::new(stamp, world_id);
    let planar = |(x, y): (f64, f64)| Vector3 { x, y, z: 0.0 };
    let [x, y, z, w] = quaternion_of_heading(frame, out.psi_d_rad);
    let ye_m = match frame {
        WorldFrame::Ned => out.errors.ye_m,
        // The path frame's y axis follows the world's handedness.
        WorldFrame::Enu => -out.errors.ye_m,
    };
    OutputMessages {
        heading_ref: Float64 {
            data: frame.heading_to_yaw(out.psi_d_rad),
        },
        surge_ref: Float64 { data: out.u_rd_m_s },
        heading_ref_stamped: QuaternionStamped {
            header: world.clone(),
            quaternion: Quaternion { x, y, z, w },
        },
        surge_ref_stamped: TwistStamped {
            header: Header::new(stamp, body_id),
            twist: Twist {
                linear: Vector3 {
                    x: out.u_rd_m_s,
                    y: 0.0,
                    z: 0.0,
                },
                angular: Vector3::default(),
            },
        },
        current: out.current().map(|c| {
            (
                Float64 { data: c.speed_m_s },
                Float64 {
                    data: frame.heading_to_yaw(c.direction_rad),
                },
                Vector3Stamped {
                    header: world.clone(),
                    vector: planar(frame.vector_from_ned(c.velocity_ned_m_s)),
                },
            )
        }),
        tracking_error: Vector3Stamped {
            header: world,
            vector: planar((out.errors.xe_m, ye_m)),
        },
    }
}

/// The estimate's status as `guidance/current/status`: level OK only when
/// converged; the direction in `frame` (a heading in NED, a yaw in ENU).
pub fn estimate_status(node_name: &str, e: &EstimateReport, frame: WorldFrame) -> DiagnosticStatus {
    DiagnosticStatus {
        level: e.level() as u8,
        name: format!("{node_name}: current estimate"),
        message: e.message(),
        hardware_id: String::new(),
        values: vec![
            KeyValue::new("status", e.status.name()),
            KeyValue::new("speed_m_s", format!("{:.6}", e.speed_m_s)),
            KeyValue::new(
                "direction_rad",
                format!("{:.6}", frame.heading_to_yaw(e.direction_rad)),
            ),
            KeyValue::new("uncertainty_m_s", format!("{:.6}", e.uncertainty_m_s)),
            KeyValue::new(
                "direction_uncertainty_deg",
                format!("{:.3}", e.direction_uncertainty_rad.to_degrees()),
            ),
            KeyValue::new("learned_s", format!("{:.1}", e.learned_s)),
            KeyValue::new("reason", &e.reason),
        ],
    }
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

/// What `guidance/path_status` says.
pub enum PathState {
    /// No path yet: the node steers nothing (WARN: not a fault, not OK).
    Waiting,
    /// A path of this many waypoints is in force (OK).
    Accepted(usize),
    /// A path was refused for this reason (ERROR).
    Rejected(String),
    /// The vessel passed the last waypoint (OK).
    Complete,
}

/// What `guidance/path_status` says about a path: waiting for one (WARN),
/// accepted or complete (OK) or rejected (ERROR), the path's stamp and
/// frame, so the sender can match it to what it sent.
pub fn path_status(node_name: &str, msg: Option<&Path>, state: &PathState) -> DiagnosticStatus {
    let (level, message) = match state {
        PathState::Waiting => (
            DiagnosticStatus::WARN,
            "waiting for a path: publish nav_msgs/Path on guidance/path or set waypoints; no references until then".to_string(),
        ),
        PathState::Accepted(n) => (
            DiagnosticStatus::OK,
            format!("accepted: {n} waypoints in force"),
        ),
        PathState::Rejected(e) => (
            DiagnosticStatus::ERROR,
            format!("rejected: {e}; the previous path stays in force"),
        ),
        PathState::Complete => (
            DiagnosticStatus::OK,
            "route complete: the vessel passed the last waypoint; surge_ref 0".to_string(),
        ),
    };
    let mut values = vec![KeyValue::new(
        "source",
        if msg.is_some() {
            "guidance/path"
        } else {
            "parameters"
        },
    )];
    if let Some(m) = msg {
        values.push(KeyValue::new(
            "stamp_sec",
            m.header.stamp.to_nanos().div_euclid(1_000_000_000),
        ));
        values.push(KeyValue::new(
            "stamp_nanosec",
            m.header.stamp.to_nanos().rem_euclid(1_000_000_000),
        ));
        values.push(KeyValue::new("frame_id", &m.header.frame_id));
        values.push(KeyValue::new("poses", m.poses.len()));
    }
    DiagnosticStatus {
        level,
        name: format!("{node_name}: path"),
        message,
        hardware_id: String::new(),
        values,
    }
}
