"""guidance_node alone, for a vessel stack that brings its own navigation
and autopilot: a managed node in the vessel's namespace, its inputs and
references remapped to the stack's topics.

    ros2 launch adaptive_los guidance.launch.py namespace:=boat7 \\
        params_file:=/path/to/boat7_guidance.yaml \\
        position_topic:=nav/ned_position heading_topic:=nav/yaw \\
        heading_ref_topic:=autopilot/psi_ref autostart:=false

With autostart:=false the node waits unconfigured for a lifecycle manager
(nav2_lifecycle_manager, `ros2 lifecycle set`). Relative topic names
resolve under the namespace. `--show-args` lists every argument.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import LifecycleNode
from launch_ros.substitutions import FindPackageShare

PACKAGE = "adaptive_los"

# (launch argument, the node's own topic name, what it carries)
TOPICS = [
    ("position_topic", "nav/position", "geometry_msgs/PointStamped, NED position (m)"),
    ("heading_topic", "nav/heading", "std_msgs/Float64, heading (rad from North)"),
    ("velocity_topic", "nav/relative_velocity", "geometry_msgs/TwistStamped, velocity through the water"),
    ("path_topic", "guidance/path", "nav_msgs/Path, a new path"),
    ("heading_ref_topic", "guidance/heading_ref", "std_msgs/Float64, psi_d (rad)"),
    ("surge_ref_topic", "guidance/surge_ref", "std_msgs/Float64, u_rd (m/s)"),
]


def generate_launch_description():
    args = [
        DeclareLaunchArgument("namespace", default_value="vessel", description="The vessel's namespace."),
        DeclareLaunchArgument(
            "params_file",
            default_value=PathJoinSubstitution([FindPackageShare(PACKAGE), "msg_config", "guidance_node.yaml"]),
            description="Parameter file (default: the paper's Section VI values)."),
        DeclareLaunchArgument("use_sim_time", default_value="false", description="Follow /clock."),
        DeclareLaunchArgument("autostart", default_value="true",
                              description="Configure and activate at start; false: wait for a lifecycle manager."),
        DeclareLaunchArgument("log_level", default_value="info", description="debug, info, warn, error or fatal."),
    ]
    args += [DeclareLaunchArgument(arg, default_value=topic, description=what) for arg, topic, what in TOPICS]
    return LaunchDescription(args + [
        LifecycleNode(
            package=PACKAGE,
            executable="guidance_node",
            name="los_guidance",
            namespace=LaunchConfiguration("namespace"),
            parameters=[
                LaunchConfiguration("params_file"),
                {"use_sim_time": LaunchConfiguration("use_sim_time"),
                 "autostart": LaunchConfiguration("autostart")},
            ],
            remappings=[(topic, LaunchConfiguration(arg)) for arg, topic, _ in TOPICS],
            ros_arguments=["--log-level", LaunchConfiguration("log_level")],
            output="screen",
        ),
    ])
