"""guidance_node under bad input, seen from rclpy: dropped messages make
/diagnostics WARN with per-reason counts and put a warning on /rosout
(rcl_interfaces/msg/Log, as rclpy receives it); stale inputs make it STALE
and it resumes by itself; SIGINT ends it within 1 s with exit code 0.
No output ever carries a non-finite number.

The Rust-side tests of the same behaviour, in more depth, are
crates/adaptive_los_logic/tests/faults_logic.rs (no DDS) and tests/faults_dds.rs.
"""

import math
import os
import signal
import time
from pathlib import Path

import pytest

from conftest import BIN_DIR, REPO, RustNode

DOMAIN = 51
UP_PATTERN = r"\s(/\S*) up: "
GAMMA_P = math.atan2(200.0, 60.0)


def guidance_bin():
    path = Path(os.environ.get("GUIDANCE_NODE_BIN", BIN_DIR / "guidance_node"))
    if not path.exists():
        pytest.fail(f"{path} not built: run `cargo build --release --bins` (tests/run_all.sh does)")
    return str(path)


def start_guidance():
    env = {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    env.pop("ROS_LOCALHOST_ONLY", None)
    params = str(REPO / "msg_config" / "guidance_node.yaml")
    node = RustNode([guidance_bin(), "--ros-args", "--params-file", params], env=env, ready_pattern=UP_PATTERN)
    assert node.fqn == "/vessel/los_guidance", node.output()
    return node


class Session:
    def __init__(self):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PointStamped, TwistStamped
        from rcl_interfaces.msg import Log
        from rclpy.executors import SingleThreadedExecutor
        from std_msgs.msg import Float64

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=DOMAIN)
        self.node = rclpy.create_node("py_faults", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        n = self.node
        self.pos = n.create_publisher(PointStamped, "/vessel/nav/position", 10)
        self.hdg = n.create_publisher(Float64, "/vessel/nav/heading", 10)
        self.vel = n.create_publisher(TwistStamped, "/vessel/nav/relative_velocity", 10)
        self.diags, self.rosout, self.refs, self.non_finite = [], [], [], []
        n.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 50)
        n.create_subscription(Log, "/rosout", lambda m: self.rosout.append(m), 100)
        for topic in ("heading_ref", "surge_ref", "current/speed", "current/direction"):
            n.create_subscription(Float64, f"/vessel/guidance/{topic}", self._on_ref(topic), 100)
        self.t0 = time.monotonic()

    def _on_ref(self, topic):
        def on(m):
            self.refs.append((topic, m.data))
            if not math.isfinite(m.data):
                self.non_finite.append((topic, m.data))

        return on

    def _on_diag(self, msg):
        for s in msg.status:
            # `byte` fields arrive as bytes of length 1 in rclpy.
            level = s.level[0] if isinstance(s.level, (bytes, bytearray)) else int(s.level)
            self.diags.append((level, s.message, {kv.key: kv.value for kv in s.values}))

    def close(self):
        import rclpy

        self.executor.remove_node(self.node)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

    def stamp(self):
        return 1000.0 + time.monotonic() - self.t0

    def send(self, t, north=None, east=None, psi=GAMMA_P, ur=5.0):
        from builtin_interfaces.msg import Time
        from geometry_msgs.msg import PointStamped, TwistStamped
        from std_msgs.msg import Float64

        s = 5.0 * (t - 1000.0)
        north = s * math.cos(GAMMA_P) if north is None else north
        east = s * math.sin(GAMMA_P) if east is None else east
        stamp = Time(sec=int(t), nanosec=int((t - int(t)) * 1e9))
        self.hdg.publish(Float64(data=float(psi)))
        v = TwistStamped()
        v.header.stamp = stamp
        v.twist.linear.x = float(ur)
        self.vel.publish(v)
        p = PointStamped()
        p.header.stamp = stamp
        p.point.x, p.point.y = float(north), float(east)
        self.pos.publish(p)

    def spin_for(self, seconds, every=None):
        deadline = time.monotonic() + seconds
        next_send = time.monotonic()
        while time.monotonic() < deadline:
            if every is not None and time.monotonic() >= next_send:
                every()
                next_send += 0.05
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, pred, timeout, what, every=None):
        deadline = time.monotonic() + timeout
        next_send = time.monotonic()
        while not pred():
            if time.monotonic() > deadline:
                last = self.diags[-1] if self.diags else None
                pytest.fail(f"{what}: not within {timeout} s; last diagnostics {last}")
            if every is not None and time.monotonic() >= next_send:
                every()
                next_send += 0.05
            self.executor.spin_once(timeout_sec=0.01)


@pytest.fixture(scope="module")
def session():
    s = Session()
    yield s
    s.close()


@pytest.fixture(scope="module")
def guidance(session):
    node = start_guidance()
    session.spin_until(
        lambda: session.pos.get_subscription_count() > 0 and session.hdg.get_subscription_count() > 0,
        20.0,
        "discovery",
    )
    session.spin_for(0.5)
    yield node
    node.stop()


def good(session):
    return lambda: session.send(session.stamp())


def test_bad_inputs_warn_on_diagnostics_and_rosout(guidance, session):
    session.spin_until(
        lambda: session.diags and session.diags[-1][0] == 0, 8.0, "OK with good inputs", every=good(session)
    )
    from std_msgs.msg import Float64

    for _ in range(3):
        session.hdg.publish(Float64(data=float("nan")))
        t = session.stamp()
        session.send(t, north=float("inf"))
        session.send(t - 0.5)  # before the last step: stamp_backwards
        session.spin_for(0.02)
    session.spin_until(
        lambda: any(
            lvl == 1
            and "dropped" in msg
            and int(v.get("dropped_non_finite", "0")) >= 2
            and int(v.get("dropped_stamp_backwards", "0")) >= 1
            for lvl, msg, v in session.diags
        ),
        5.0,
        "WARN with the drop counts",
        every=good(session),
    )
    session.spin_until(
        lambda: any("dropped heading message (non_finite)" in m.msg for m in session.rosout)
        and any("dropped position message (non_finite)" in m.msg for m in session.rosout),
        5.0,
        "warnings on /rosout",
        every=good(session),
    )
    warn = [m for m in session.rosout if "dropped" in m.msg]
    assert all(m.level == 30 and m.name == "vessel.los_guidance" for m in warn), warn
    # Rate limited: three bad headings, one line (the rest summarised later).
    assert sum("dropped heading message (non_finite)" in m.msg for m in session.rosout) == 1
    # The WARN clears once a report period passes without a drop.
    session.spin_until(
        lambda: session.diags[-1][0] == 0 and session.diags[-1][2].get("dropped_since_last_report") == "0",
        4.0,
        "OK again",
        every=good(session),
    )
    assert session.refs and not session.non_finite


def test_stale_heading_is_named_and_the_node_resumes(guidance, session):
    def positions_only():
        t = session.stamp()
        s = 5.0 * (t - 1000.0)
        from geometry_msgs.msg import PointStamped

        p = PointStamped()
        p.header.stamp.sec, p.header.stamp.nanosec = int(t), int((t - int(t)) * 1e9)
        p.point.x, p.point.y = s * math.cos(GAMMA_P), s * math.sin(GAMMA_P)
        session.pos.publish(p)

    session.spin_for(1.3, every=positions_only)
    n_refs = len(session.refs)
    session.spin_until(
        lambda: session.diags[-1][0] == 3 and "stale heading" in session.diags[-1][1],
        4.0,
        "STALE naming heading",
        every=positions_only,
    )
    assert len(session.refs) == n_refs, "no references while stale"
    session.spin_until(
        lambda: session.diags[-1][0] <= 1 and len(session.refs) > n_refs + 10,
        4.0,
        "references and OK again",
        every=good(session),
    )
    assert not session.non_finite


def test_sigint_ends_the_node_within_one_second():
    node = start_guidance()
    time.sleep(0.5)
    t0 = time.monotonic()
    node.proc.send_signal(signal.SIGINT)
    rc = node.proc.wait(5.0)
    took = time.monotonic() - t0
    node.stop()
    assert rc == 0, node.output()
    assert took < 1.0, f"{took:.3f} s"
