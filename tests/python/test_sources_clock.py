"""Sources and clocks that can be trusted (issue 13, defects 6 and 10),
observed from rclpy as a vessel stack would:

- two vessel_sim_nodes publishing the same topics: the guidance node names
  the two publishers on /diagnostics and /rosout;
- use_sim_time with no /clock: STALE, no references; a /clock that stops
  while every input keeps coming (a paused simulation driven step by step):
  WARN, inputs aged on the wall clock; and once heading and velocity stop
  too: STALE with the reason, no references.
"""

import time

import pytest

from node_harness import Outputs, RosSession, diag_values, start_guidance, start_sim

DOMAIN = 59


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_sources_clock")
    yield s
    s.close()


class Diags:
    def __init__(self, session):
        from diagnostic_msgs.msg import DiagnosticArray
        from rcl_interfaces.msg import Log

        self.statuses = []
        self.rosout = []
        self.subs = [
            session.node.create_subscription(
                DiagnosticArray, "/diagnostics", lambda m: self.statuses.extend(m.status), 50
            ),
            session.node.create_subscription(Log, "/rosout", lambda m: self.rosout.append(m.msg), 100),
        ]
        self.session = session

    def guidance(self):
        g = [s for s in self.statuses if "los_guidance" in s.name]
        return g[-1] if g else None

    def destroy(self):
        for s in self.subs:
            self.session.node.destroy_subscription(s)


def test_two_sims_on_the_same_topics_are_named(session):
    from diagnostic_msgs.msg import DiagnosticStatus

    from node_harness import latched_qos

    diags = Diags(session)
    status = type("S", (), {"current": []})()
    status_sub = session.node.create_subscription(
        DiagnosticStatus, "/vessel/guidance/current/status", status.current.append, latched_qos()
    )
    guidance = start_guidance(DOMAIN)
    sims = [start_sim(DOMAIN, "-p", "wait_for_guidance_s:=0.0")]
    try:
        session.spin_until(
            lambda: diags.guidance() is not None and diag_values(diags.guidance()).get("publishers_position") == "1",
            timeout=20.0,
            what="one publisher on position",
        )
        sims.append(start_sim(DOMAIN, "-p", "wait_for_guidance_s:=0.0", "-p", "start_north_m:=100.0"))
        session.spin_until(
            lambda: diag_values(diags.guidance()).get("publishers_position") == "2",
            timeout=20.0,
            what="two publishers on position in the diagnostics",
        )
        g = diags.guidance()
        print(f"two sims: {g.message}")
        assert "2 publishers on position" in g.message
        session.spin_until(
            lambda: any("publishers on" in m for m in diags.rosout),
            timeout=10.0,
            what="/rosout naming the two sources",
        )
        # The estimate is held and says why; the second sim's samples are
        # dropped (the first one stays in use), and counted.
        session.spin_until(
            lambda: status.current and diag_values(status.current[-1]).get("status") == "held",
            timeout=10.0,
            what="current/status held",
        )
        v = diag_values(status.current[-1])
        print(f"two sims: current/status {status.current[-1].message}")
        assert "two publishers" in v["reason"], v
        assert int(diag_values(diags.guidance())["dropped_other_source"]) > 0
    finally:
        for s in sims:
            s.stop()
        guidance.stop()
        diags.destroy()
        session.node.destroy_subscription(status_sub)


def test_use_sim_time_without_or_with_a_stopped_clock_is_stale(session):
    from geometry_msgs.msg import PointStamped, TwistStamped
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64

    diags = Diags(session)
    out = Outputs(session, names=["heading_ref"])
    node = session.node
    pos = node.create_publisher(PointStamped, "/vessel/nav/position", 10)
    hdg = node.create_publisher(Float64, "/vessel/nav/heading", 10)
    vel = node.create_publisher(TwistStamped, "/vessel/nav/relative_velocity", 10)
    clock = node.create_publisher(Clock, "/clock", 10)
    guidance = start_guidance(DOMAIN, "-p", "use_sim_time:=true")
    t = [100.0]
    only_position = [False]

    def send(with_clock):
        t[0] += 0.05
        sec, nsec = int(t[0]), int((t[0] % 1.0) * 1e9)
        if with_clock:
            c = Clock()
            c.clock.sec, c.clock.nanosec = sec, nsec
            clock.publish(c)
        if not only_position[0]:
            h = Float64()
            h.data = 0.5
            hdg.publish(h)
            v = TwistStamped()
            v.header.stamp.sec, v.header.stamp.nanosec = sec, nsec
            v.header.frame_id = "base_link_frd"
            v.twist.linear.x = 5.0
            vel.publish(v)
        p = PointStamped()
        p.header.stamp.sec, p.header.stamp.nanosec = sec, nsec
        p.header.frame_id = "ned"
        p.point.x, p.point.y = -20.0 + 0.1 * (t[0] - 100.0), 10.0
        pos.publish(p)

    def run(seconds, with_clock):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            send(with_clock)
            session.spin_once(0.05)

    try:
        # No /clock at all: inputs flow, nothing is steered.
        run(3.0, with_clock=False)
        g = diags.guidance()
        assert g is not None and "no /clock has arrived" in g.message, g and g.message
        assert out.count["heading_ref"] == 0
        # /clock runs: references.
        run(3.0, with_clock=True)
        assert out.count["heading_ref"] > 10, out.count
        session.spin_until(
            lambda: diag_values(diags.guidance()).get("clock") == "ok", timeout=5.0, what="clock ok"
        )
        # /clock stops while every input keeps coming (a paused simulation
        # driven step by step, a lockstep harness): WARN, inputs aged on
        # the wall clock, references go on.
        run(2.5, with_clock=False)
        g = diags.guidance()
        assert g.level == b"\x01" and "/clock has not advanced" in g.message, (g.level, g.message)
        n_paused = out.count["heading_ref"]
        run(1.0, with_clock=False)
        assert out.count["heading_ref"] > n_paused + 5
        # ... and then heading and velocity stop too, positions go on: STALE
        # with the reason, no references (issue 13, defect 6).
        stopped = time.monotonic()
        only_position[0] = True
        session.spin_until(
            lambda: (send(False) or True) and "inputs stopped" in diags.guidance().message,
            timeout=5.0,
            what="STALE naming the stopped inputs",
        )
        noticed = time.monotonic() - stopped
        n_stale = out.count["heading_ref"]
        run(1.0, with_clock=False)
        print(
            f"/clock and heading/velocity stopped: STALE after {noticed:.2f} s ({diags.guidance().message}); "
            f"{out.count['heading_ref'] - n_stale} references after"
        )
        assert diags.guidance().level == b"\x03"
        assert noticed < 3.5
        assert out.count["heading_ref"] == n_stale
    finally:
        guidance.stop()
        out.destroy()
        diags.destroy()
        for p in (pos, hdg, vel, clock):
            node.destroy_publisher(p)
