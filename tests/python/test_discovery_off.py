"""`ROS_AUTOMATIC_DISCOVERY_RANGE=OFF` as in ROS 2: no automatic discovery at
all (issue 24). It behaved as LOCALHOST: a local participant found the node
and set `k1`. Now a guidance node started with OFF sends no announcement and
takes none, so an rclpy participant on the same host and domain sees neither
the node nor its services for 5 s, and cannot set a parameter; the same node
with LOCALHOST is found (the control, in the same domain, after it).
"""

import time

from conftest import RustNode
from node_harness import GUIDANCE_NODE, UP_PATTERN, RosSession, guidance_bin, node_env, paper_params_for_any_node

DOMAIN = 76
LOOK_S = 5.0


def _guidance(range_value):
    env = node_env(DOMAIN, ROS_AUTOMATIC_DISCOVERY_RANGE=range_value)
    return RustNode(
        [guidance_bin(), "--ros-args", "--params-file", str(paper_params_for_any_node())],
        env=env,
        ready_pattern=UP_PATTERN,
    )


def _look(seconds):
    """What a fresh rclpy participant (LOCALHOST) finds within `seconds`:
    (node names, whether set_parameters is available, set result or None)."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    s = RosSession(DOMAIN, "discovery_probe")
    try:
        client = s.node.create_client(SetParameters, f"{GUIDANCE_NODE}/set_parameters")
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and not client.service_is_ready():
            s.spin_once(0.05)
        names = {f"{ns.rstrip('/')}/{n}" for n, ns in s.node.get_node_names_and_namespaces()}
        ready = client.service_is_ready()
        result = None
        if ready:
            req = SetParameters.Request()
            req.parameters = [
                Parameter(
                    name="k1",
                    value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=12.0),
                )
            ]
            future = client.call_async(req)
            s.executor.spin_until_future_complete(future, timeout_sec=5.0)
            result = future.result().results[0].successful if future.done() else None
        return names, ready, result
    finally:
        s.close()


def test_off_keeps_a_local_participant_from_discovering_the_node():
    g = _guidance("OFF")
    try:
        names, ready, result = _look(LOOK_S)
        assert GUIDANCE_NODE not in names, names
        assert not ready and result is None
        assert g.proc.poll() is None, g.output()
    finally:
        g.stop()


def test_localhost_control_is_discovered_and_takes_the_parameter():
    g = _guidance("LOCALHOST")
    try:
        names, ready, result = _look(10.0)
        assert ready, f"set_parameters not seen with LOCALHOST; nodes: {names}"
        assert result is True
    finally:
        g.stop()


def test_static_peers_are_said_to_be_ignored():
    env = node_env(DOMAIN, ROS_AUTOMATIC_DISCOVERY_RANGE="OFF", ROS_STATIC_PEERS="127.0.0.1")
    g = RustNode(
        [guidance_bin(), "--ros-args", "--params-file", str(paper_params_for_any_node())],
        env=env,
        ready_pattern=UP_PATTERN,
    )
    try:
        time.sleep(0.2)
        assert "ROS_STATIC_PEERS is not supported" in g.output(), g.output()
    finally:
        g.stop()


