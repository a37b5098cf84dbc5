# Topics, message types and QoS of both nodes (defaults; every name is
# remappable with `-r from:=to`, the namespace with `-r __ns:=/other`).
# Relative names resolve under the node namespace, /vessel by default.
#
# QoS: every publisher is RELIABLE, KEEP_LAST 10, VOLATILE (what rclpy
# subscribers expect by default), except the current estimate, which is
# RELIABLE, KEEP_LAST 1, TRANSIENT_LOCAL ("latched"): a late-joining
# subscriber that asks for transient-local gets the latest estimate at once;
# a default (volatile) subscriber still matches and gets every new one.
# (RustDDS 0.15 trims a writer's history to the depth only every 6 s, so a
# subscriber joining within 6 s of a publication may first get a few older
# samples: take the newest.)
# Every writer keeps at most 256 samples for repair (DDS RESOURCE_LIMITS
# max_samples; without it RustDDS keeps up to 8192 per writer whenever its
# readers are best-effort or absent).
# Every sensor subscription is BEST_EFFORT, KEEP_LAST 10, VOLATILE, so it
# matches both reliable publishers (rclpy's default) and best-effort sensor
# publishers. The path is a command that must not be lost: two RELIABLE
# subscriptions, one VOLATILE (rclpy's default publisher), one
# TRANSIENT_LOCAL (a latched path published before the node started).
frames:
  rule: "from each message's frame_id (REP 103/105): world `ned` or `*_ned` = NED, any other name (map, odom, earth) = ENU; body `*_frd` = FRD, any other name (base_link) = FLU; empty = parameters default_world_frame / default_body_frame (ned / frd)"
  inside: local NED, radians, heading clockwise from North in (-pi, pi], body FRD (x forward, y starboard)
  outputs: "output_frame ned (default) or enu (REP 103 yaw, counter-clockwise from East; x East)"
  geodetic: "navsatfix and waypoints_geo: WGS84 about the datum (azimuthal equidistant)"
guidance_node:
  subscribes:
    nav/position:          {type: geometry_msgs/msg/PointStamped, qos: best_effort, note: "pose_input split; one guidance step per message; dt from header stamps"}
    nav/heading:           {type: std_msgs/msg/Float64, qos: best_effort, note: "pose_input split; psi rad, NED"}
    nav/odometry:          {type: nav_msgs/msg/Odometry, qos: best_effort, note: "pose_input odometry; pose only (its twist is over ground)"}
    nav/fix:               {type: sensor_msgs/msg/NavSatFix, qos: best_effort, note: "pose_input navsatfix; about the datum; NO_FIX dropped"}
    nav/imu:               {type: sensor_msgs/msg/Imu, qos: best_effort, note: "pose_input navsatfix; heading from the orientation"}
    nav/relative_velocity: {type: geometry_msgs/msg/TwistStamped, qos: best_effort, note: "through the water; linear.x = ur, linear.y = vr (sign per body frame)"}
    guidance/path:         {type: nav_msgs/msg/Path, qos: reliable+reliable_transient_local, note: "replaces the waypoints; frame per frame_id; the transient-local reader is made once a latched writer is discovered"}
    /clock:                {type: rosgraph_msgs/msg/Clock, qos: best_effort, note: "only while use_sim_time is true (at start or set later)"}
  publishes:
    guidance/heading_ref:         {type: std_msgs/msg/Float64, qos: reliable, note: "psi_d rad (NED heading, or ENU yaw)"}
    guidance/surge_ref:           {type: std_msgs/msg/Float64, qos: reliable, note: u_rd m/s}
    guidance/heading_ref_stamped: {type: geometry_msgs/msg/QuaternionStamped, qos: reliable, note: "psi_d as a yaw quaternion in output_frame"}
    guidance/surge_ref_stamped:   {type: geometry_msgs/msg/TwistStamped, qos: reliable, note: "linear.x = u_rd"}
    guidance/path_status:         {type: diagnostic_msgs/msg/DiagnosticStatus, qos: reliable_transient_local, note: "latest path accepted (OK) or rejected (ERROR), with its stamp"}
    guidance/current/speed:       {type: std_msgs/msg/Float64, qos: reliable_transient_local, note: Uc_hat m/s}
    guidance/current/direction:   {type: std_msgs/msg/Float64, qos: reliable_transient_local, note: "beta_c_hat rad, direction the current flows toward"}
    guidance/current/velocity:    {type: geometry_msgs/msg/Vector3Stamped, qos: reliable_transient_local, note: "Vc_hat in output_frame (ned: x North, y East)"}
    guidance/current/status:      {type: diagnostic_msgs/msg/DiagnosticStatus, qos: reliable_transient_local, note: "the estimate's status: level OK converged, WARN converging or held, ERROR invalid; values status, uncertainty_m_s, direction_uncertainty_deg, reason"}
    guidance/tracking_error:      {type: geometry_msgs/msg/Vector3Stamped, qos: reliable, note: "x = xe, y = ye, m"}
    /diagnostics:                 {type: diagnostic_msgs/msg/DiagnosticArray, qos: reliable, note: "1 Hz; says the lifecycle state"}
    ~/transition_event:           {type: lifecycle_msgs/msg/TransitionEvent, qos: reliable, note: "every lifecycle transition"}
    /parameter_events:            {type: rcl_interfaces/msg/ParameterEvent, qos: reliable}
    /rosout:                      {type: rcl_interfaces/msg/Log, qos: reliable, note: "logger <namespace>.<node>, e.g. vessel.los_guidance"}
  services:                       # under the node's name, lifecycle_msgs/srv/*; plus the rcl_interfaces parameter services
    ~/change_state:               ChangeState
    ~/get_state:                  GetState
    ~/get_available_states:       GetAvailableStates
    ~/get_available_transitions:  GetAvailableTransitions
    ~/get_transition_graph:       GetAvailableTransitions
  stamps: "outputs carry the stamp of the position message they answer"
vessel_sim_node:
  subscribes:
    guidance/heading_ref: {type: std_msgs/msg/Float64, qos: best_effort}
    guidance/surge_ref:   {type: std_msgs/msg/Float64, qos: best_effort}
  publishes:
    nav/position:          {type: geometry_msgs/msg/PointStamped, qos: reliable}
    nav/heading:           {type: std_msgs/msg/Float64, qos: reliable}
    nav/relative_velocity: {type: geometry_msgs/msg/TwistStamped, qos: reliable, note: "frame base_link_frd"}
    nav/odometry:          {type: nav_msgs/msg/Odometry, qos: reliable, note: "with publish_odometry: map (ENU) / base_link (FLU), twist over ground"}
    sim/current_truth:     {type: geometry_msgs/msg/Vector3Stamped, qos: reliable_transient_local}
    /clock:                {type: rosgraph_msgs/msg/Clock, qos: reliable, note: "when time_scale != 1 or publish_clock"}
    /parameter_events:     {type: rcl_interfaces/msg/ParameterEvent, qos: reliable}
    /rosout:               {type: rcl_interfaces/msg/Log, qos: reliable, note: "logger <namespace>.<node>"}
  stamps: simulated time, starting at 0
