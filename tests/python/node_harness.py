"""Helpers for the rclpy tests of the two product nodes, `guidance_node` and
`vessel_sim_node` (tests/python/test_nodes_*.py).

Every test module runs in its own DDS domain (``ROS_DOMAIN_ID``), with its
own rclpy context, so the modules cannot hear each other's nodes even if a
process were slow to die, and the session-wide ``rclpy_node`` of the smoke
tests (default domain) sees none of this traffic.

Environment:
  GUIDANCE_NODE_BIN   default $ADAPTIVE_LOS_BIN_DIR/guidance_node
  VESSEL_SIM_NODE_BIN default $ADAPTIVE_LOS_BIN_DIR/vessel_sim_node
  (ADAPTIVE_LOS_BIN_DIR: default target/release; see conftest.py)
"""

import math
import tempfile
import os
import time
from pathlib import Path

import pytest

from conftest import BIN_DIR, REPO, RustNode

GUIDANCE_NODE = "/vessel/los_guidance"
SIM_NODE = "/vessel/vessel_sim"
GUIDANCE_PARAMS = REPO / "msg_config" / "guidance_node.yaml"
SIM_PARAMS = REPO / "msg_config" / "vessel_sim_node.yaml"

# Both nodes log "<fully qualified node name> up: ..." once their
# publishers, subscriptions and parameter services exist.
UP_PATTERN = r"\s(/\S*) up: "

# Section VI (msg_config/*.yaml, also the built-in defaults).
SECTION_VI = {
    "waypoints": [0.0, 0.0, 60.0, 200.0],
    "lookahead_m": 50.0,
    "virtual_speed_m_s": 5.0,
    "kx": 0.5,
    "k1": 10.0,
    "k2": 0.8,
    "k3": 10.0,
    "k4": 1.0,
    "theta_y_bound_m_s": 2.5,
    "alpha_sat": 1.0,
    "s_max": 0.99,
    "epsilon_m_s": 0.001,
    "u_rd_min_m_s": 0.0,
    "u_rd_max_m_s": 20.0,
    "max_relative_speed_m_s": 30.0,
    "max_step_s": 5.0,
    "input_timeout_s": 1.0,
    "use_sim_time": False,
}
CURRENT_SPEED = 1.0
CURRENT_DIRECTION_DEG = -40.0
# The Section VI path and current in NED.
WAYPOINTS = ((0.0, 0.0), (60.0, 200.0))
GAMMA_P = math.atan2(WAYPOINTS[1][1] - WAYPOINTS[0][1], WAYPOINTS[1][0] - WAYPOINTS[0][0])
VX = CURRENT_SPEED * math.cos(math.radians(CURRENT_DIRECTION_DEG))
VY = CURRENT_SPEED * math.sin(math.radians(CURRENT_DIRECTION_DEG))


def cross_track(north, east):
    """ye of a point w.r.t. the Section VI path line, path frame (eq. (2));
    > 0 is starboard of the path."""
    dn, de = north - WAYPOINTS[0][0], east - WAYPOINTS[0][1]
    return -dn * math.sin(GAMMA_P) + de * math.cos(GAMMA_P)


def _bin(env, name):
    path = Path(os.environ.get(env, BIN_DIR / name))
    if not path.exists():
        pytest.fail(f"{path} not built: run `cargo build --release --bins` (tests/run_all.sh does)")
    return str(path)


def guidance_bin():
    return _bin("GUIDANCE_NODE_BIN", "guidance_node")


def sim_bin():
    return _bin("VESSEL_SIM_NODE_BIN", "vessel_sim_node")


def node_env(domain_id, **extra):
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    env.pop("ROS_LOCALHOST_ONLY", None)
    env.update({k: str(v) for k, v in extra.items()})
    return env


def paper_params_for_any_node():
    """msg_config/guidance_node.yaml with its section for any node name
    (`/**:`), so that a test that renames the node (`-r __node:=...`) runs
    the paper's scenario too."""
    path = Path(tempfile.gettempdir()) / f"guidance_paper_any_{os.getpid()}.yaml"
    if not path.exists():
        path.write_text(GUIDANCE_PARAMS.read_text().replace("/**/los_guidance:", "/**:"))
    return path


def start_guidance(domain_id, *ros_args, expect_fqn=GUIDANCE_NODE, mission=True):
    """guidance_node with `ros_args`; with `mission` and no parameter file
    of the test's own, on msg_config/guidance_node.yaml (the paper's path:
    a bare node has none and publishes no references)."""
    if mission and "--params-file" not in ros_args:
        ros_args = ("--params-file", str(paper_params_for_any_node()), *ros_args)
    node = RustNode(
        [guidance_bin(), "--ros-args", *ros_args], env=node_env(domain_id), ready_pattern=UP_PATTERN
    )
    assert node.fqn == expect_fqn, node.output()
    return node


def start_sim(domain_id, *ros_args, expect_fqn=SIM_NODE):
    node = RustNode([sim_bin(), "--ros-args", *ros_args], env=node_env(domain_id), ready_pattern=UP_PATTERN)
    assert node.fqn == expect_fqn, node.output()
    return node


class RosSession:
    """An rclpy context + node + executor in one DDS domain."""

    def __init__(self, domain_id, name):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._clients = {}

    def close(self):
        import rclpy

        self.executor.remove_node(self.node)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

    def spin_once(self, timeout=0.05):
        self.executor.spin_once(timeout_sec=timeout)

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.spin_once(min(0.05, max(0.0, deadline - time.monotonic())))

    def spin_until(self, predicate, timeout=15.0, step=None, what="condition"):
        """Spin until `predicate()` is truthy and return its value; `step()`
        runs every cycle. Fails the test after `timeout` wall seconds."""
        deadline = time.monotonic() + timeout
        while True:
            if step is not None:
                step()
            self.spin_once(0.02)
            value = predicate()
            if value:
                return value
            if time.monotonic() > deadline:
                pytest.fail(f"{what}: not met within {timeout} s")

    def spin_future(self, future, timeout=15.0, what="future"):
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            self.spin_once(0.05)
        assert future.done(), f"{what}: no answer within {timeout} s"
        return future.result()

    def call(self, srv_type, name, request, timeout=15.0):
        """Calls a service, one client per name (see conftest.call_service
        on why clients are reused)."""
        client = self._clients.get(name)
        if client is None:
            client = self.node.create_client(srv_type, name)
            self._clients[name] = client
        assert client.wait_for_service(timeout_sec=timeout), f"service {name} not available"
        return self.spin_future(client.call_async(request), timeout, what=name)

    # ------------------------------------------------------ parameters --
    def list_parameters(self, node_fqn):
        from rcl_interfaces.srv import ListParameters

        resp = self.call(ListParameters, f"{node_fqn}/list_parameters", ListParameters.Request())
        return list(resp.result.names)

    def get_parameters(self, node_fqn, names):
        """{name: python value} via get_parameters."""
        from rcl_interfaces.srv import GetParameters

        resp = self.call(GetParameters, f"{node_fqn}/get_parameters", GetParameters.Request(names=list(names)))
        assert len(resp.values) == len(names), resp
        return {n: param_value(v) for n, v in zip(names, resp.values)}

    def set_parameters(self, node_fqn, values):
        """Sets {name: python value}; returns {name: SetParametersResult}."""
        from rcl_interfaces.srv import SetParameters

        params = [make_parameter(n, v) for n, v in values.items()]
        resp = self.call(SetParameters, f"{node_fqn}/set_parameters", SetParameters.Request(parameters=params))
        assert len(resp.results) == len(params), resp
        return dict(zip(values, resp.results))


def make_parameter(name, value):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue

    if isinstance(value, bool):
        v = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
    elif isinstance(value, float):
        v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    elif isinstance(value, int):
        v = ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
    elif isinstance(value, str):
        v = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    elif isinstance(value, (list, tuple)):
        v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=[float(x) for x in value])
    else:
        raise TypeError(value)
    return Parameter(name=name, value=v)


def param_value(v):
    from rcl_interfaces.msg import ParameterType as T

    return {
        T.PARAMETER_NOT_SET: lambda: None,
        T.PARAMETER_BOOL: lambda: v.bool_value,
        T.PARAMETER_INTEGER: lambda: v.integer_value,
        T.PARAMETER_DOUBLE: lambda: v.double_value,
        T.PARAMETER_STRING: lambda: v.string_value,
        T.PARAMETER_DOUBLE_ARRAY: lambda: list(v.double_array_value),
        T.PARAMETER_INTEGER_ARRAY: lambda: list(v.integer_array_value),
        T.PARAMETER_STRING_ARRAY: lambda: list(v.string_array_value),
        T.PARAMETER_BOOL_ARRAY: lambda: list(v.bool_array_value),
    }[v.type]()


def stamp_s(header):
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


def time_msg(t_s):
    from builtin_interfaces.msg import Time

    sec = math.floor(t_s)
    nsec = int(round((t_s - sec) * 1e9))
    if nsec >= 1_000_000_000:
        sec, nsec = sec + 1, nsec - 1_000_000_000
    return Time(sec=int(sec), nanosec=nsec)


def diag_values(status):
    return {kv.key: kv.value for kv in status.values}


def wrap_deg(a):
    return (a + 180.0) % 360.0 - 180.0


def make_path(points, stamp_s, frame_id="ned"):
    """A nav_msgs/Path through `points` (x, y in the frame `frame_id`)."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = time_msg(stamp_s)
    for x, y in points:
        p = PoseStamped()
        p.pose.position.x, p.pose.position.y = float(x), float(y)
        msg.poses.append(p)
    return msg


def path_status_for(statuses, stamp):
    """The latest guidance/path_status that answers the path stamped `stamp`."""
    for s in reversed(statuses):
        v = diag_values(s)
        if v.get("stamp_sec") == str(stamp.sec) and v.get("stamp_nanosec") == str(stamp.nanosec):
            return s
    return None


def latched_qos():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


class Outputs:
    """Subscribes to every guidance output under `prefix` (default
    /vessel/guidance) and keeps the latest message of each plus histories."""

    TOPICS = {
        "heading_ref": "std_msgs/Float64",
        "surge_ref": "std_msgs/Float64",
        "current/speed": "std_msgs/Float64",
        "current/direction": "std_msgs/Float64",
        "current/velocity": "geometry_msgs/Vector3Stamped",
        "tracking_error": "geometry_msgs/Vector3Stamped",
    }

    def __init__(self, session, prefix="/vessel/guidance", names=None, remap=None):
        from geometry_msgs.msg import Vector3Stamped
        from std_msgs.msg import Float64

        types = {"std_msgs/Float64": Float64, "geometry_msgs/Vector3Stamped": Vector3Stamped}
        self.session = session
        self.latest = {}
        self.count = {}
        self.history = {}
        self.subs = []
        remap = remap or {}
        for name in names or self.TOPICS:
            topic = remap.get(name, f"{prefix}/{name}")
            self.count[name] = 0
            self.history[name] = []
            self.subs.append(
                session.node.create_subscription(
                    types[self.TOPICS[name]], topic, lambda m, n=name: self._on(n, m), 100
                )
            )

    def _on(self, name, msg):
        self.latest[name] = msg
        self.count[name] += 1
        if name in ("tracking_error", "current/velocity"):
            self.history[name].append((stamp_s(msg.header), msg.vector.x, msg.vector.y))
        else:
            # Float64 carries no stamp: pair it with the latest error stamp.
            te = self.latest.get("tracking_error")
            self.history[name].append((stamp_s(te.header) if te else float("nan"), msg.data))

    def sim_time(self):
        te = self.latest.get("tracking_error")
        return stamp_s(te.header) if te is not None else -1.0

    def destroy(self):
        for s in self.subs:
            self.session.node.destroy_subscription(s)
        self.subs = []


class NavFeed:
    """Publishes the guidance node's inputs as a vessel stack would, and
    steps it in lockstep with `step()`."""

    def __init__(self, session, outputs, prefix="/vessel"):
        from geometry_msgs.msg import PointStamped, TwistStamped
        from std_msgs.msg import Float64

        node = session.node
        self.session, self.out = session, outputs
        self.pos = node.create_publisher(PointStamped, f"{prefix}/nav/position", 10)
        self.hdg = node.create_publisher(Float64, f"{prefix}/nav/heading", 10)
        self.vel = node.create_publisher(TwistStamped, f"{prefix}/nav/relative_velocity", 10)
        self.resent = 0
        self.answered_once = False

    def wait_matched(self, timeout=20.0):
        pubs = (self.pos, self.hdg, self.vel)
        self.session.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in pubs)
            and all(s.get_publisher_count() > 0 for s in self.out.subs),
            timeout=timeout,
            what="discovery of guidance_node's topics",
        )

    def send(self, t, north, east, psi, ur, vr=0.0):
        """heading, relative velocity, then position, all for time t."""
        from geometry_msgs.msg import PointStamped, TwistStamped
        from std_msgs.msg import Float64

        stamp = time_msg(t)
        self.hdg.publish(Float64(data=float(psi)))
        vel = TwistStamped()
        vel.header.stamp = stamp
        vel.header.frame_id = "base_link_frd"
        vel.twist.linear.x, vel.twist.linear.y = float(ur), float(vr)
        self.vel.publish(vel)
        pos = PointStamped()
        pos.header.stamp = stamp
        pos.header.frame_id = "ned"
        pos.point.x, pos.point.y = float(north), float(east)
        self.pos.publish(pos)

    def step(self, t, north, east, psi, ur, vr=0.0, answer_timeout=0.5, tries=10):
        """Sends the inputs for time t and waits for heading_ref, surge_ref
        and the tracking_error stamped t; re-sends on a timeout (the node's
        subscriptions are best-effort, and right after discovery the first
        samples can be lost). Returns (psi_d, u_rd, xe, ye)."""
        out = self.out
        before = dict(out.count)
        if not self.answered_once:
            # Right after discovery one side may not have matched the other
            # yet (slow on a loaded machine): give the first step longer.
            tries = max(tries, 40)

        def answered():
            te = out.latest.get("tracking_error")
            return (
                te is not None
                and abs(stamp_s(te.header) - t) < 1e-6
                and out.count["heading_ref"] > before["heading_ref"]
                and out.count["surge_ref"] > before["surge_ref"]
            )

        for attempt in range(tries):
            if attempt:
                self.resent += 1
            self.send(t, north, east, psi, ur, vr)
            deadline = time.monotonic() + answer_timeout
            while not answered() and time.monotonic() < deadline:
                self.session.spin_once(0.01)
            if answered():
                self.answered_once = True
                break
        else:
            pytest.fail(f"no answer to the position stamped {t:.3f} s after {tries} tries")
        assert out.count["heading_ref"] == before["heading_ref"] + 1, "more than one heading_ref for one position"
        assert out.count["surge_ref"] == before["surge_ref"] + 1, "more than one surge_ref for one position"
        te = out.latest["tracking_error"].vector
        return out.latest["heading_ref"].data, out.latest["surge_ref"].data, te.x, te.y

    def destroy(self):
        for p in (self.pos, self.hdg, self.vel):
            self.session.node.destroy_publisher(p)
