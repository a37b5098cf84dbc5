"""Section VI closed loop over ROS 2: vessel_sim_node and guidance_node
(a managed node that configures and activates itself) in one namespace,
with the package's parameter files.

    ros2 launch adaptive_los closed_loop.launch.py
    ros2 launch adaptive_los closed_loop.launch.py namespace:=boat7 time_scale:=10.0

Arguments (`ros2 launch adaptive_los closed_loop.launch.py --show-args`):
namespace, time_scale (!= 1 makes the sim publish /clock), use_sim_time
(follows time_scale unless given), guidance_params, sim_params, log_level.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution, PythonExpression
from launch_ros.actions import LifecycleNode, Node
from launch_ros.substitutions import FindPackageShare

PACKAGE = "adaptive_los"


def _config(name):
    return PathJoinSubstitution([FindPackageShare(PACKAGE), "msg_config", name])


def generate_launch_description():
    namespace = LaunchConfiguration("namespace")
    time_scale = LaunchConfiguration("time_scale")
    use_sim_time = LaunchConfiguration("use_sim_time")
    log_level = LaunchConfiguration("log_level")
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="vessel",
                              description="Namespace of both nodes (e.g. boat7)."),
        DeclareLaunchArgument("time_scale", default_value="1.0",
                              description="Simulated seconds per wall second; != 1 publishes /clock."),
        DeclareLaunchArgument(
            "use_sim_time",
            default_value=PythonExpression(["'true' if float('", time_scale, "') != 1.0 else 'false'"]),
            description="Guidance on /clock time (default: whenever time_scale != 1)."),
        DeclareLaunchArgument("guidance_params", default_value=_config("guidance_node.yaml"),
                              description="Parameter file of the guidance node."),
        DeclareLaunchArgument("sim_params", default_value=_config("vessel_sim_node.yaml"),
                              description="Parameter file of the simulated vessel."),
        DeclareLaunchArgument("log_level", default_value="info",
                              description="debug, info, warn, error or fatal."),
        Node(
            package=PACKAGE,
            executable="vessel_sim_node",
            name="vessel_sim",
            namespace=namespace,
            parameters=[LaunchConfiguration("sim_params"), {"time_scale": time_scale}],
            ros_arguments=["--log-level", log_level],
            output="screen",
        ),
        LifecycleNode(
            package=PACKAGE,
            executable="guidance_node",
            name="los_guidance",
            namespace=namespace,
            parameters=[LaunchConfiguration("guidance_params"), {"use_sim_time": use_sim_time}],
            ros_arguments=["--log-level", log_level],
            output="screen",
        ),
    ])
