<?xml version="1.0" encoding="UTF-8"?>
<!--
  SROS2 access policy of both nodes (sros2's policy format 0.2.0, as
  `ros2 security create_permission` reads it), of a read-only monitor
  and of a mission planner.
  launch_scripts/sros2_keystore.py turns it into each enclave's signed DDS
  permissions: a topic becomes rt/<name>; a service one replies to becomes
  a subscription to rq/<name>Request and a publication of rr/<name>Reply;
  a service one requests, the other way round. Names resolve as in ROS:
  relative ones under the profile's ns, ~/ under the node.
  Every grant also gets ros_discovery_info (the ROS graph of rmw_dds_common,
  which ros2-client publishes and reads) and DENY for all else.

  The topics are msg_config/topics.yaml's (a test checks they agree), plus
  /clock to subscribe for both nodes: ros2-client's spinner reads it.
-->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/vessel/los_guidance">
      <profiles>
        <profile ns="/vessel" node="los_guidance">
          <topics subscribe="ALLOW">
            <topic>nav/position</topic>
            <topic>nav/heading</topic>
            <topic>nav/odometry</topic>
            <topic>nav/fix</topic>
            <topic>nav/imu</topic>
            <topic>nav/relative_velocity</topic>
            <topic>guidance/path</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>guidance/heading_ref</topic>
            <topic>guidance/surge_ref</topic>
            <topic>guidance/heading_ref_stamped</topic>
            <topic>guidance/surge_ref_stamped</topic>
            <topic>guidance/path_status</topic>
            <topic>guidance/current/speed</topic>
            <topic>guidance/current/direction</topic>
            <topic>guidance/current/velocity</topic>
            <topic>guidance/current/status</topic>
            <topic>guidance/tracking_error</topic>
            <topic>/diagnostics</topic>
            <topic>~/transition_event</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/change_state</service>
            <service>~/get_state</service>
            <service>~/get_available_states</service>
            <service>~/get_available_transitions</service>
            <service>~/get_transition_graph</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/vessel/vessel_sim">
      <profiles>
        <profile ns="/vessel" node="vessel_sim">
          <topics subscribe="ALLOW">
            <topic>guidance/heading_ref</topic>
            <topic>guidance/surge_ref</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>nav/position</topic>
            <topic>nav/heading</topic>
            <topic>nav/relative_velocity</topic>
            <topic>nav/odometry</topic>
            <topic>sim/current_truth</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- A shore-side monitor: reads the position, the references, the
         estimate and the diagnostics; may read the guidance node's
         parameters, not set them; publishes no topic a vessel reads
         (only those parameter requests). -->
    <enclave path="/vessel/monitor">
      <profiles>
        <profile ns="/vessel" node="monitor">
          <topics subscribe="ALLOW">
            <topic>nav/position</topic>
            <topic>guidance/heading_ref</topic>
            <topic>guidance/surge_ref</topic>
            <topic>guidance/path_status</topic>
            <topic>guidance/current/speed</topic>
            <topic>guidance/current/direction</topic>
            <topic>guidance/current/velocity</topic>
            <topic>guidance/current/status</topic>
            <topic>guidance/tracking_error</topic>
            <topic>sim/current_truth</topic>
            <topic>/diagnostics</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services request="ALLOW">
            <service>los_guidance/get_parameters</service>
            <service>los_guidance/list_parameters</service>
            <service>los_guidance/describe_parameters</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- A mission planner: sends paths (guidance/path replaces the
         waypoints) and reads whether they were taken. -->
    <enclave path="/vessel/planner">
      <profiles>
        <profile ns="/vessel" node="planner">
          <topics subscribe="ALLOW">
            <topic>guidance/path_status</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>guidance/path</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
