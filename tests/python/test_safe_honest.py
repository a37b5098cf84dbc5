"""Safe and honest on a real boat (issue 22), from rclpy as a vessel stack:

- a bare guidance_node (no path) publishes no surge reference and says it
  waits for a path; a nav_msgs/Path from a default-QoS rclpy publisher
  starts it;
- an independent REP 105 boat (Odometry in `map`, FLU twist) whose top
  speed, 2.0 m/s through the water, is below the particle's Ut = 3 m/s, in
  0.5 m/s of current toward 120 deg: the particle waits for it, the boat
  ends on the line with the estimate within 0.05 m/s and 3 deg of the
  truth, converged, |xe| under 5.3 m all along (docs/EQUATIONS.md 10.1),
  both with the hull's limit given (u_rd_max_m_s = 2) and left at its
  default (20 m/s: the follow check finds the hull slow); with
  `end_of_path: stop` the boat is told to stop once it passed the last
  waypoint, and path_status says the route is complete;
- one ur = 0 sample among steady ones moves psi_d by less than 0.01 rad.

The boat runs in lockstep with the node (one step per answered position,
dt = 0.05 s of its own time): heading first order (1 s) toward psi_d,
surge first order (2 s) toward min(u_rd, 2.0).
"""

import math
import time

import pytest

from node_harness import (
    GUIDANCE_NODE,
    Outputs,
    RosSession,
    diag_values,
    latched_qos,
    make_path,
    start_guidance,
    stamp_s,
    time_msg,
)

DOMAIN = 63
DT_S = 0.05
TOP_SPEED = 2.0
UT = 3.0
CURRENT = (0.5, 120.0)  # m/s, deg toward (NED)
PATH_NED = [(0.0, 0.0), (500.0, 0.0)]  # 500 m North
# The `waypoints` parameter is local NED, [n0, e0, n1, e1].
WAYPOINTS_NED = "[" + ", ".join(f"{c:.1f}" for p in PATH_NED for c in p) + "]"
SMALL_BOAT = (
    "-p", "lookahead_m:=20.0",
    "-p", f"virtual_speed_m_s:={UT}",
    "-p", "theta_y_bound_m_s:=1.0",
    "-p", "pose_input:=odometry",
    "-p", "output_frame:=enu",
    "-p", "input_timeout_s:=5.0",
)


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_small_boat")
    yield s
    s.close()


def ned_to_enu(north, east):
    return east, north


class Statuses:
    def __init__(self, session):
        from diagnostic_msgs.msg import DiagnosticStatus

        self.path, self.current = [], []
        self.session = session
        self.subs = [
            session.node.create_subscription(
                DiagnosticStatus, "/vessel/guidance/path_status", self.path.append, latched_qos()
            ),
            session.node.create_subscription(
                DiagnosticStatus, "/vessel/guidance/current/status", self.current.append, latched_qos()
            ),
        ]

    def destroy(self):
        for s in self.subs:
            self.session.node.destroy_subscription(s)


class Rep105Boat:
    """Odometry (ENU `map`, yaw from East) and an FLU `base_link` twist,
    as a REP 105 stack publishes them; answers read in ENU."""

    def __init__(self, session, out):
        from geometry_msgs.msg import TwistStamped
        from nav_msgs.msg import Odometry

        node = session.node
        self.session, self.out = session, out
        self.odom = node.create_publisher(Odometry, "/vessel/nav/odometry", 10)
        self.vel = node.create_publisher(TwistStamped, "/vessel/nav/relative_velocity", 10)
        self.north, self.east, self.psi, self.ur = 0.0, 5.0, 0.0, 0.0
        self.t = 0.0

    def wait_matched(self):
        """Discovery, then the boat at rest until the node answers: the
        first answers can be lost while each side still learns of the
        other, and a stamp once stepped is not stepped again."""
        self.session.spin_until(
            lambda: self.odom.get_subscription_count() > 0
            and self.vel.get_subscription_count() > 0
            and all(s.get_publisher_count() > 0 for s in self.out.subs),
            timeout=20.0,
            what="discovery",
        )
        self.t = -10.0
        answered = lambda: (
            "tracking_error" in self.out.latest
            and abs(stamp_s(self.out.latest["tracking_error"].header) - self.t) < 1e-6
        )
        while not answered():
            assert self.t < 0.0, "no answer to a boat at rest for 10 s"
            self.t += DT_S
            self.send()
            self.session.spin_for(DT_S)
        self.t += DT_S

    def send(self, ur=None):
        from geometry_msgs.msg import TwistStamped
        from nav_msgs.msg import Odometry

        stamp = time_msg(self.t)
        v = TwistStamped()
        v.header.stamp, v.header.frame_id = stamp, "base_link"
        v.twist.linear.x = float(self.ur if ur is None else ur)  # FLU: y port, 0 here
        self.vel.publish(v)
        o = Odometry()
        o.header.stamp, o.header.frame_id = stamp, "map"
        o.child_frame_id = "base_link"
        o.pose.pose.position.x, o.pose.pose.position.y = ned_to_enu(self.north, self.east)
        yaw = math.pi / 2 - self.psi  # REP 103 yaw from the NED heading
        o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        self.odom.publish(o)

    def step(self, ur=None, tries=20):
        """Sends the state at self.t and waits for the answer stamped t:
        (psi_d NED, u_rd, xe, ye NED)."""
        out, t = self.out, self.t
        for _ in range(tries):
            self.send(ur)
            deadline = time.monotonic() + 0.5
            while time.monotonic() < deadline:
                self.session.spin_once(0.005)
                te = out.latest.get("tracking_error")
                if te is not None and abs(stamp_s(te.header) - t) < 1e-6 and "surge_ref" in out.latest:
                    yaw = out.latest["heading_ref"].data
                    # output_frame enu: yaw from East, ye positive to port.
                    return math.pi / 2 - yaw, out.latest["surge_ref"].data, te.vector.x, -te.vector.y
        pytest.fail(f"no answer to the position stamped {t:.2f} s")

    def advance(self, psi_d, u_rd):
        err = math.atan2(math.sin(psi_d - self.psi), math.cos(psi_d - self.psi))
        self.psi += err * DT_S / 1.0
        self.ur += (min(u_rd, TOP_SPEED) - self.ur) * DT_S / 2.0
        vx = self.ur * math.cos(self.psi) + CURRENT[0] * math.cos(math.radians(CURRENT[1]))
        vy = self.ur * math.sin(self.psi) + CURRENT[0] * math.sin(math.radians(CURRENT[1]))
        self.north += vx * DT_S
        self.east += vy * DT_S
        self.t += DT_S

    def destroy(self):
        for p in (self.odom, self.vel):
            self.session.node.destroy_publisher(p)


def test_no_path_no_motion_and_a_default_qos_path_starts_it(session):
    from nav_msgs.msg import Path

    out = Outputs(session, names=["surge_ref", "heading_ref", "tracking_error"])
    statuses = Statuses(session)
    boat = Rep105Boat(session, out)
    guidance = start_guidance(DOMAIN, *SMALL_BOAT, mission=False)
    try:
        assert "waypoints []" in guidance.output() or "no path" in guidance.output(), guidance.output()
        session.spin_until(lambda: statuses.path, timeout=10.0, what="path_status")
        waiting = statuses.path[-1]
        print(f"no path: path_status level {waiting.level!r}: {waiting.message}")
        assert waiting.level == b"\x01" and "waiting for a path" in waiting.message
        # 10 s of a boat at rest sending its pose at 20 Hz: no reference.
        end = time.monotonic() + 10.0
        sent = 0
        while time.monotonic() < end:
            boat.send()
            boat.t += DT_S
            sent += 1
            session.spin_for(DT_S)
        assert out.count["surge_ref"] == 0, out.history["surge_ref"][:5]
        assert out.count["heading_ref"] == 0
        # rclpy's default publisher QoS (reliable, volatile, depth 10).
        pub = session.node.create_publisher(Path, "/vessel/guidance/path", 10)
        session.spin_until(lambda: pub.get_subscription_count() > 0, timeout=10.0, what="path matched")
        pub.publish(make_path([ned_to_enu(*p) for p in PATH_NED], 1.0, frame_id="map"))
        session.spin_until(
            lambda: statuses.path and "accepted" in statuses.path[-1].message,
            timeout=10.0,
            what="path accepted",
        )
        psi_d, u_rd, xe, ye = boat.step()
        print(f"{sent} poses without a path, no reference; with one: u_rd {u_rd:.2f} m/s")
        assert u_rd > 0.05
        session.node.destroy_publisher(pub)
    finally:
        guidance.stop()
        boat.destroy()
        out.destroy()
        statuses.destroy()


@pytest.mark.parametrize("limit", ["u_rd_max_m_s:=2.0", "default"])
def test_a_boat_slower_than_the_particle_ends_on_the_line_with_a_true_estimate(session, limit):
    out = Outputs(session, names=["surge_ref", "heading_ref", "tracking_error"])
    statuses = Statuses(session)
    boat = Rep105Boat(session, out)
    args = [*SMALL_BOAT, "-p", f"waypoints:={WAYPOINTS_NED}"]
    if limit != "default":
        args += ["-p", limit]
    guidance = start_guidance(DOMAIN, *args, mission=False)
    try:
        boat.wait_matched()
        max_xe, passed_at, stopped_at = 0.0, None, None
        while boat.t < 400.0:
            psi_d, u_rd, xe, ye = boat.step()
            max_xe = max(max_xe, abs(xe))
            if passed_at is None and boat.north >= PATH_NED[-1][0]:
                passed_at = boat.t
            if passed_at is not None and stopped_at is None and u_rd < 0.05:
                stopped_at = boat.t
            if stopped_at is not None and boat.t > passed_at + 30.0:
                break
            boat.advance(psi_d, u_rd)
        session.spin_until(lambda: statuses.current, timeout=5.0, what="current/status")
        status = statuses.current[-1]
        v = diag_values(status)
        speed = float(v["speed_m_s"])
        # output_frame enu: the direction is a yaw; back to a NED heading.
        direction_deg = math.degrees(math.pi / 2 - float(v["direction_rad"]))
        dir_err = (direction_deg - CURRENT[1] + 180.0) % 360.0 - 180.0
        print(
            f"{limit}: max |xe| {max_xe:.2f} m, passed the end at {passed_at} s, told to stop at {stopped_at} s; "
            f"estimate {speed:.4f} m/s toward {direction_deg:.2f} deg ({v['status']}, uncertainty {v['uncertainty_m_s']}); "
            f"path_status: {statuses.path[-1].message}"
        )
        assert max_xe < 5.3
        assert passed_at is not None and stopped_at is not None and stopped_at <= passed_at + 30.0
        assert abs(speed - CURRENT[0]) < 0.05 and abs(dir_err) < 3.0
        # Held once the route is complete; converged before that.
        assert v["status"] == "held" and "route complete" in v["reason"], v
        assert "route complete" in statuses.path[-1].message
        if limit == "default":
            assert "the hull does not make the surge asked" in guidance.output(), guidance.output()[-2000:]
        else:
            assert "is above the hull's u_rd_max_m_s" in guidance.output(), guidance.output()[-2000:]
    except BaseException:
        print("guidance:\n" + guidance.output()[-3000:])
        raise
    finally:
        guidance.stop()
        boat.destroy()
        out.destroy()
        statuses.destroy()


def test_one_zero_surge_sample_does_not_kick_the_heading_reference(session):
    out = Outputs(session, names=["surge_ref", "heading_ref", "tracking_error"])
    boat = Rep105Boat(session, out)
    guidance = start_guidance(DOMAIN, *SMALL_BOAT, "-p", f"waypoints:={WAYPOINTS_NED}", mission=False)
    try:
        boat.wait_matched()
        while boat.t < 60.0:
            psi_d, u_rd, _, _ = boat.step()
            boat.advance(psi_d, u_rd)
        before, _, _, _ = boat.step()
        boat.advance(before, u_rd)
        kicked, _, _, _ = boat.step(ur=0.0)
        boat.advance(kicked, u_rd)
        after, _, _, _ = boat.step()
        print(f"psi_d {before:.5f} -> {kicked:.5f} (ur = 0 sample) -> {after:.5f} rad")
        assert abs(kicked - before) < 0.01
        assert abs(after - before) < 0.01
    finally:
        guidance.stop()
        boat.destroy()
        out.destroy()
