"""guidance_node alone, for a vessel stack that brings its own navigation
and autopilot: a managed node in the vessel's namespace, its inputs and
references remapped to the stack's topics.

A REP 105 stack (Odometry in `map`, a through-the-water twist in
`base_link`, answers in ENU), starting from the small-boat gains:

    ros2 launch adaptive_los guidance.launch.py namespace:=boat7 \\
        params_file:=$(ros2 pkg prefix adaptive_los)/share/adaptive_los/msg_config/guidance_boat.yaml \\
        pose_input:=odometry output_frame:=enu \\
        odometry_topic:=/boat7/odometry/filtered velocity_topic:=/boat7/dvl/twist \\
        heading_ref_topic:=/boat7/autopilot/yaw_ref surge_ref_topic:=/boat7/autopilot/surge_ref

With no params_file the node starts on its defaults and has no mission: it
publishes no reference until a path arrives (`path_topic`, a nav_msgs/Path).
pose_input and output_frame are set only when given (otherwise the params
file's value, else the node's default: split, ned). With autostart:=false
the node waits unconfigured for a lifecycle manager (nav2_lifecycle_manager,
`ros2 lifecycle set`). Relative topic names resolve under the namespace.
`--show-args` lists every argument.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode

PACKAGE = "adaptive_los"

# (launch argument, the node's own topic name, what it carries)
TOPICS = [
    ("position_topic", "nav/position", "geometry_msgs/PointStamped, NED position (m); pose_input split"),
    ("heading_topic", "nav/heading", "std_msgs/Float64, heading (rad from North); pose_input split"),
    ("odometry_topic", "nav/odometry", "nav_msgs/Odometry, pose (REP 105 map/odom ENU or *_ned); pose_input odometry"),
    ("fix_topic", "nav/fix", "sensor_msgs/NavSatFix, position (WGS84); pose_input navsatfix"),
    ("imu_topic", "nav/imu", "sensor_msgs/Imu, heading from the orientation; pose_input navsatfix"),
    ("velocity_topic", "nav/relative_velocity", "geometry_msgs/TwistStamped, velocity through the water"),
    ("path_topic", "guidance/path", "nav_msgs/Path, the mission (replaces the waypoints)"),
    ("heading_ref_topic", "guidance/heading_ref", "std_msgs/Float64, psi_d (rad, NED heading or ENU yaw)"),
    ("surge_ref_topic", "guidance/surge_ref", "std_msgs/Float64, u_rd (m/s)"),
    ("heading_ref_stamped_topic", "guidance/heading_ref_stamped",
     "geometry_msgs/QuaternionStamped, psi_d in output_frame"),
    ("surge_ref_stamped_topic", "guidance/surge_ref_stamped", "geometry_msgs/TwistStamped, linear.x = u_rd"),
    ("current_velocity_topic", "guidance/current/velocity",
     "geometry_msgs/Vector3Stamped, the current estimate in output_frame"),
]

# Parameters a launch argument sets only when it is given (not empty).
OPTIONAL_PARAMS = [
    ("pose_input", "split, odometry or navsatfix (empty: the params file's, else split)."),
    ("output_frame", "ned or enu: frame of the references and the estimate (empty: the params file's, else ned)."),
]


def _guidance_node(context):
    """The node, with the parameters that were given (a launch argument that
    stays empty does not override the params file)."""
    given = {name: LaunchConfiguration(name).perform(context) for name, _ in OPTIONAL_PARAMS}
    params_file = LaunchConfiguration("params_file").perform(context)
    # Substitutions, not performed strings: launch_ros reads them as YAML
    # ("true" a bool), as it does any parameter given by a substitution.
    overrides = {"use_sim_time": LaunchConfiguration("use_sim_time"),
                 "autostart": LaunchConfiguration("autostart")}
    overrides.update({name: LaunchConfiguration(name) for name, value in given.items() if value})
    return [
        LifecycleNode(
            package=PACKAGE,
            executable="guidance_node",
            name="los_guidance",
            namespace=LaunchConfiguration("namespace"),
            parameters=([params_file] if params_file else []) + [overrides],
            remappings=[(topic, LaunchConfiguration(arg)) for arg, topic, _ in TOPICS],
            ros_arguments=["--log-level", LaunchConfiguration("log_level")],
            output="screen",
        )
    ]


def generate_launch_description():
    args = [
        DeclareLaunchArgument("namespace", default_value="vessel", description="The vessel's namespace."),
        DeclareLaunchArgument(
            "params_file", default_value="",
            description="Parameter file (e.g. share/adaptive_los/msg_config/guidance_boat.yaml, or one "
                        "`adaptive_los tune` wrote); empty: the node's defaults, no mission."),
        DeclareLaunchArgument("use_sim_time", default_value="false", description="Follow /clock."),
        DeclareLaunchArgument("autostart", default_value="true",
                              description="Configure and activate at start; false: wait for a lifecycle manager."),
        DeclareLaunchArgument("log_level", default_value="info", description="debug, info, warn, error or fatal."),
    ]
    args += [DeclareLaunchArgument(name, default_value="", description=what) for name, what in OPTIONAL_PARAMS]
    args += [DeclareLaunchArgument(arg, default_value=topic, description=what) for arg, topic, what in TOPICS]
    return LaunchDescription(args + [OpaqueFunction(function=_guidance_node)])
