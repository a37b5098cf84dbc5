"""rclpy <-> Rust smoke tests against the `ros_echo` example node.

The Rust node is started as

    ros_echo --ros-args -r __ns:=/smoke -r __node:=rust_echo
             --params-file <file> -p gain:=2.0 -p use_sim_time:=true
             -r /smoke/point_in:=/smoke/point_in_remapped

so these tests also check name/namespace remapping, parameter-file and
command-line parameter precedence, and sim time from `/clock`.
"""

import os
import signal
import subprocess

import pytest

from conftest import RustNode, call_service, echo_bin, spin_until

NODE = "/smoke/rust_echo"

PARAMS_YAML = """\
/**:
  ros__parameters:
    gain: 1.5
    label: from_wildcard
/smoke/rust_echo:
  ros__parameters:
    label: from_file
"""


@pytest.fixture(scope="module")
def echo(tmp_path_factory):
    params = tmp_path_factory.mktemp("params") / "echo.yaml"
    params.write_text(PARAMS_YAML)
    node = RustNode(
        [
            echo_bin(),
            "--ros-args",
            "-r", "__ns:=/smoke",
            "-r", "__node:=rust_echo",
            "--params-file", str(params),
            "-p", "gain:=2.0",
            "-p", "use_sim_time:=true",
            "-r", "/smoke/point_in:=/smoke/point_in_remapped",
        ]
    )
    assert node.fqn == NODE
    yield node
    node.stop()


def double_param(value):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue

    return Parameter(
        name="gain", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    )


def set_params(node, params):
    from rcl_interfaces.srv import SetParameters

    resp = call_service(node, SetParameters, f"{NODE}/set_parameters", SetParameters.Request(parameters=params))
    assert len(resp.results) == len(params)
    return resp.results


def get_params(node, names):
    from rcl_interfaces.srv import GetParameters

    return call_service(node, GetParameters, f"{NODE}/get_parameters", GetParameters.Request(names=names)).values


def test_float64_is_multiplied_by_gain(echo, rclpy_node):
    from std_msgs.msg import Float64

    got = []
    sub = rclpy_node.create_subscription(Float64, "/smoke/out", lambda m: got.append(m.data), 10)
    pub = rclpy_node.create_publisher(Float64, "/smoke/in", 10)
    try:
        spin_until(rclpy_node, lambda: got, step=lambda: pub.publish(Float64(data=21.5)))
        assert got[0] == 43.0
    finally:
        rclpy_node.destroy_subscription(sub)
        rclpy_node.destroy_publisher(pub)


def test_point_stamped_on_remapped_topic_with_sim_time_stamp(echo, rclpy_node):
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import PointStamped
    from rosgraph_msgs.msg import Clock

    got = []
    sub = rclpy_node.create_subscription(PointStamped, "/smoke/point_out", got.append, 10)
    pub = rclpy_node.create_publisher(PointStamped, "/smoke/point_in_remapped", 10)
    clock_pub = rclpy_node.create_publisher(Clock, "/clock", 10)
    msg = PointStamped()
    msg.header.frame_id = "odom"
    msg.point.x, msg.point.y, msg.point.z = 1.25, -2.0, 0.5

    def step():
        clock_pub.publish(Clock(clock=Time(sec=1234, nanosec=500_000_000)))
        pub.publish(msg)

    def stamped():
        return [m for m in got if m.header.stamp.sec == 1234]

    try:
        out = spin_until(rclpy_node, stamped, step=step)[0]
        assert out.header.stamp.nanosec == 500_000_000
        assert out.header.frame_id == "odom"
        assert (out.point.x, out.point.y, out.point.z) == (2.5, -2.0, 0.5)
    finally:
        for entity in (sub,):
            rclpy_node.destroy_subscription(entity)
        rclpy_node.destroy_publisher(pub)
        rclpy_node.destroy_publisher(clock_pub)


def test_diagnostics(echo, rclpy_node):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    got = []
    sub = rclpy_node.create_subscription(DiagnosticArray, "/smoke/diagnostics", got.append, 10)
    try:
        msg = spin_until(rclpy_node, lambda: got)[0]
        status = msg.status[0]
        assert status.level == DiagnosticStatus.WARN
        assert status.name == "rust_echo: from_file"
        assert status.message == "smoke test"
        assert [(kv.key, kv.value) for kv in status.values] == [("gain", "2")]
    finally:
        rclpy_node.destroy_subscription(sub)


def test_latched_path_reaches_late_subscriber(echo, rclpy_node):
    from nav_msgs.msg import Path
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got = []
    sub = rclpy_node.create_subscription(Path, "/smoke/path", got.append, qos)
    try:
        path = spin_until(rclpy_node, lambda: got)[0]
        assert path.header.frame_id == "map"
        assert [(p.pose.position.x, p.pose.position.y) for p in path.poses] == [
            (0.0, 0.0),
            (100.0, 0.0),
            (100.0, 100.0),
        ]
        assert path.poses[0].pose.orientation.w == 1.0
    finally:
        rclpy_node.destroy_subscription(sub)


def test_list_parameters(echo, rclpy_node):
    from rcl_interfaces.srv import ListParameters

    resp = call_service(rclpy_node, ListParameters, f"{NODE}/list_parameters", ListParameters.Request())
    assert sorted(resp.result.names) == ["gain", "label", "use_sim_time"]


def test_get_parameters_show_file_and_cli_precedence(echo, rclpy_node):
    from rcl_interfaces.msg import ParameterType

    gain, label, sim, missing = get_params(rclpy_node, ["gain", "label", "use_sim_time", "nope"])
    assert (gain.type, gain.double_value) == (ParameterType.PARAMETER_DOUBLE, 2.0)  # -p beats the file
    assert (label.type, label.string_value) == (ParameterType.PARAMETER_STRING, "from_file")  # exact beats /**
    assert (sim.type, sim.bool_value) == (ParameterType.PARAMETER_BOOL, True)
    assert missing.type == ParameterType.PARAMETER_NOT_SET


def test_rejected_set_returns_reason(echo, rclpy_node):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue

    (bad,) = set_params(rclpy_node, [double_param(-1.0)])
    assert not bad.successful
    assert "gain must be a positive finite number" in bad.reason

    wrong_type = Parameter(name="gain", value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="x"))
    undeclared = Parameter(name="no_such", value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=1))
    r_type, r_undeclared = set_params(rclpy_node, [wrong_type, undeclared])
    assert not r_type.successful and "type" in r_type.reason
    assert not r_undeclared.successful and "not declared" in r_undeclared.reason  # as rclcpp says

    (gain,) = get_params(rclpy_node, ["gain"])
    assert gain.double_value == 2.0


def test_accepted_set_changes_behaviour(echo, rclpy_node):
    from std_msgs.msg import Float64

    (ok,) = set_params(rclpy_node, [double_param(3.0)])
    assert ok.successful, ok.reason
    got = []
    sub = rclpy_node.create_subscription(Float64, "/smoke/out", lambda m: got.append(m.data), 10)
    pub = rclpy_node.create_publisher(Float64, "/smoke/in", 10)
    try:
        spin_until(rclpy_node, lambda: 30.0 in got, step=lambda: pub.publish(Float64(data=10.0)))
    finally:
        rclpy_node.destroy_subscription(sub)
        rclpy_node.destroy_publisher(pub)
        (restored,) = set_params(rclpy_node, [double_param(2.0)])
        assert restored.successful


def test_async_parameter_client(echo, rclpy_node):
    import rclpy

    parameter_client = pytest.importorskip("rclpy.parameter_client")
    client = parameter_client.AsyncParameterClient(rclpy_node, NODE)
    assert client.wait_for_services(timeout_sec=15.0)
    future = client.get_parameters(["label"])
    rclpy.spin_until_future_complete(rclpy_node, future, timeout_sec=15.0)
    assert future.result().values[0].string_value == "from_file"
    future = client.set_parameters([rclpy.parameter.Parameter("gain", value=-5.0)])
    rclpy.spin_until_future_complete(rclpy_node, future, timeout_sec=15.0)
    result = future.result().results[0]
    assert not result.successful and "positive" in result.reason


def test_sigint_stops_node_cleanly(rclpy_node):
    node = RustNode([echo_bin(), "--ros-args", "-r", "__node:=short_lived"])
    assert node.fqn == "/short_lived"
    assert node.stop(signal.SIGINT) == 0, node.output()


def test_sigterm_stops_node_cleanly(echo):
    assert echo.stop(signal.SIGTERM) == 0, echo.output()


@pytest.mark.parametrize(
    "args, env, expected",
    [
        (["--ros-args", "-p", "gain:=-1.0"], {}, "gain must be a positive finite number"),
        (["--ros-args", "-p", "gain:=abc"], {}, "expected a value of type double"),
        (["--ros-args", "--bogus"], {}, "unknown ROS argument"),
        (["--ros-args", "--params-file", "/nonexistent.yaml"], {}, "cannot read parameter file"),
        ([], {"ROS_DOMAIN_ID": "999"}, "invalid ROS_DOMAIN_ID"),
    ],
)
def test_bad_configuration_is_reported(args, env, expected):
    proc = subprocess.run(
        [echo_bin(), *args], env={**os.environ, **env}, capture_output=True, text=True, timeout=30
    )
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert expected in proc.stderr
