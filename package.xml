<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>adaptive_los</name>
  <version>0.1.0</version>
  <description>
    Adaptive LOS trajectory tracking with ocean current estimation
    (Lekkas and Fossen 2014) as ROS 2 nodes: guidance_node (a managed
    lifecycle node) and vessel_sim_node, in pure Rust on ros2-client.
  </description>
  <maintainer email="adaptive-los@example.com">adaptive_los maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Built by colcon-ros-cargo with cargo-ament-build. The nodes speak DDS
       through ros2-client (pure Rust), so no message package is needed to
       build; these are what the topics, services and launch files use. -->
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
