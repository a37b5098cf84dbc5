"""A REP 103/105 vessel stack in rclpy, with no glue: the guidance node
reads ENU `map` poses, FLU `base_link` twists, a NavSatFix with an Imu,
and a path sent once right after discovery, and answers in ENU when asked.

Each vessel is the paper's Remark 1 with a one-step delay (as in
test_nodes_rclpy_vessel.py), but kept in the stack's own convention: ENU
position (x East, y North), REP 103 yaw (counter-clockwise from East), a
current of 1 m/s toward -40 deg (NED), i.e. toward ENU yaw 130 deg.

    guidance_node --ros-args -p pose_input:=odometry -p output_frame:=enu
    guidance_node --ros-args -p pose_input:=navsatfix -p waypoints_geo:=[...]
"""

import math
import time

import pytest

from node_harness import (
    CURRENT_DIRECTION_DEG,
    CURRENT_SPEED,
    GUIDANCE_NODE,
    VX,
    VY,
    Outputs,
    RosSession,
    cross_track,
    diag_values,
    latched_qos,
    make_path,
    path_status_for,
    stamp_s,
    start_guidance,
    time_msg,
    wrap_deg,
)

DOMAIN = 52
DT_S = 0.05
STEPS = 4000  # 200 s of simulated time
START_NED = (-20.0, 10.0)  # north, east (m)
START_YAW_ENU = math.pi / 2  # facing North
SURGE_START = 5.0
# The Section VI route (0, 0) -> (60, 200) NED, as a REP 105 map (ENU) path.
ROUTE_ENU = ((0.0, 0.0), (200.0, 60.0))
# The current in ENU.
CURRENT_ENU = (VY, VX)

# A geodetic route for the NavSatFix vessel: the same line about a datum
# off Trondheim (63.44 N, 10.40 E). The vessel turns its NED position into
# latitude and longitude through the local tangent plane of WGS84 (ECEF,
# an independent check of the node's azimuthal equidistant map: within
# 1.2 km they agree to micrometres; a plate carree would be 0.2 m off).
DATUM = (63.44, 10.40)
_A, _F = 6378137.0, 1 / 298.257223563
_E2 = _F * (2 - _F)


def _ecef(lat_deg, lon_deg):
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    n = _A / math.sqrt(1 - _E2 * math.sin(la) ** 2)
    return (n * math.cos(la) * math.cos(lo), n * math.cos(la) * math.sin(lo), n * (1 - _E2) * math.sin(la))


def geo_to_ned(lat_deg, lon_deg):
    """North, east (m) of a point on the ellipsoid in the datum's tangent plane."""
    x0, y0, z0 = _ecef(*DATUM)
    x, y, z = _ecef(lat_deg, lon_deg)
    dx, dy, dz = x - x0, y - y0, z - z0
    la, lo = math.radians(DATUM[0]), math.radians(DATUM[1])
    east = -math.sin(lo) * dx + math.cos(lo) * dy
    north = -math.sin(la) * math.cos(lo) * dx - math.sin(la) * math.sin(lo) * dy + math.cos(la) * dz
    return north, east


def ned_to_geo(north, east):
    """The inverse of geo_to_ned, by Newton's method from a plate carree guess."""
    r = _A
    lat = DATUM[0] + math.degrees(north / r)
    lon = DATUM[1] + math.degrees(east / (r * math.cos(math.radians(DATUM[0]))))
    for _ in range(6):
        n, e = geo_to_ned(lat, lon)
        h = 1e-6
        n_lat, e_lat = geo_to_ned(lat + h, lon)
        n_lon, e_lon = geo_to_ned(lat, lon + h)
        j = ((n_lat - n) / h, (n_lon - n) / h, (e_lat - e) / h, (e_lon - e) / h)
        det = j[0] * j[3] - j[1] * j[2]
        dn, de = north - n, east - e
        lat += (j[3] * dn - j[1] * de) / det
        lon += (-j[2] * dn + j[0] * de) / det
    return lat, lon


ROUTE_GEO = (DATUM, ned_to_geo(60.0, 200.0))


def yaw_quaternion(yaw):
    from geometry_msgs.msg import Quaternion

    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def quaternion_yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_rep105_stack")
    yield s
    s.close()


class EnuVessel:
    """Remark 1 in ENU: holds the yaw and surge the guidance node answered
    over each step, drifts with the current; integrated exactly."""

    def __init__(self):
        self.x, self.y = START_NED[1], START_NED[0]  # east, north
        self.yaw, self.ur = START_YAW_ENU, SURGE_START

    def advance(self, yaw, ur):
        self.yaw, self.ur = yaw, ur
        self.x += DT_S * (ur * math.cos(yaw) + CURRENT_ENU[0])
        self.y += DT_S * (ur * math.sin(yaw) + CURRENT_ENU[1])

    @property
    def north_east(self):
        return self.y, self.x


def through_water_twist(stamp, ur):
    from geometry_msgs.msg import TwistStamped

    tw = TwistStamped()
    tw.header.stamp = stamp
    tw.header.frame_id = "base_link"  # FLU (REP 103): vr = 0 either way here
    tw.twist.linear.x = float(ur)
    return tw


def run_lockstep(session, out, publish_step, yaw_of_answer, steps=STEPS):
    """Steps the vessel: publish_step(t, vessel) sends one step's inputs;
    waits for the answer stamped t (re-sends on a timeout: best-effort
    inputs right after discovery); the answer's heading ref becomes the
    ENU yaw through yaw_of_answer. Returns the log (t, north, east, xe, ye)."""
    vessel = EnuVessel()
    log = []
    for k in range(steps):
        t = k * DT_S
        before = out.count["heading_ref"]

        def answered():
            te = out.latest.get("tracking_error")
            return te is not None and abs(stamp_s(te.header) - t) < 1e-6 and out.count["heading_ref"] > before

        for _ in range(10):
            publish_step(t, vessel)
            deadline = time.monotonic() + 0.5
            while not answered() and time.monotonic() < deadline:
                session.spin_once(0.01)
            if answered():
                break
        else:
            pytest.fail(f"no answer to the step at {t:.2f} s")
        te = out.latest["tracking_error"].vector
        n, e = vessel.north_east
        log.append((t, n, e, te.x, te.y))
        vessel.advance(yaw_of_answer(out.latest["heading_ref"].data), out.latest["surge_ref"].data)
    return log


def one_shot_path(session, points, frame_id, stamp_sec, topic="/vessel/guidance/path"):
    """A fresh rclpy publisher with default QoS (reliable, volatile, depth
    10) publishes the path once, as soon as it matches the node."""
    from nav_msgs.msg import Path

    pub = session.node.create_publisher(Path, topic, 10)
    msg = make_path(points, stamp_sec, frame_id)
    session.spin_until(lambda: pub.get_subscription_count() > 0, timeout=20.0, what="guidance/path matched")
    pub.publish(msg)
    return pub, msg


@pytest.fixture(scope="module")
def odometry_run(session):
    """pose_input odometry, output_frame enu, the ENU path sent once."""
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import QuaternionStamped, TwistStamped
    from nav_msgs.msg import Odometry

    node = session.node
    out = Outputs(session)
    statuses = []
    status_sub = node.create_subscription(
        DiagnosticStatus, "/vessel/guidance/path_status", statuses.append, latched_qos()
    )
    stamped = []
    stamped_sub = node.create_subscription(
        QuaternionStamped, "/vessel/guidance/heading_ref_stamped", stamped.append, 100
    )
    odom = node.create_publisher(Odometry, "/vessel/nav/odometry", 10)
    vel = node.create_publisher(TwistStamped, "/vessel/nav/relative_velocity", 10)
    # A default waypoint list far from the route, so only the Path can steer.
    guidance = start_guidance(
        DOMAIN,
        "-p", "pose_input:=odometry",
        "-p", "output_frame:=enu",
        "-p", "input_timeout_s:=5.0",
        "-p", "waypoints:=[500.0, 500.0, 600.0, 500.0]",
    )
    try:
        path_pub, path = one_shot_path(session, ROUTE_ENU, "map", 7.25)
        session.spin_until(lambda: path_status_for(statuses, path.header.stamp), timeout=10.0, what="path_status")
        accepted = path_status_for(statuses, path.header.stamp)
        session.spin_until(
            lambda: odom.get_subscription_count() > 0
            and vel.get_subscription_count() > 0
            and all(s.get_publisher_count() > 0 for s in out.subs),
            timeout=20.0,
            what="discovery",
        )

        def publish_step(t, v):
            stamp = time_msg(t)
            vel.publish(through_water_twist(stamp, v.ur))
            o = Odometry()
            o.header.stamp = stamp
            o.header.frame_id = "map"
            o.child_frame_id = "base_link"
            o.pose.pose.position.x, o.pose.pose.position.y = v.x, v.y
            o.pose.pose.orientation = yaw_quaternion(v.yaw)
            # Over ground (REP 105): not the relative velocity, not used.
            o.twist.twist.linear.x = 99.0
            odom.publish(o)

        log = run_lockstep(session, out, publish_step, yaw_of_answer=lambda yaw: yaw)
        session.spin_for(0.3)
        yield {"out": out, "log": log, "accepted": accepted, "stamped": stamped}
    finally:
        for s in (status_sub, stamped_sub):
            node.destroy_subscription(s)
        for p in (odom, vel):
            node.destroy_publisher(p)
        out.destroy()
        assert guidance.stop() == 0, guidance.output()


def test_path_in_map_frame_sent_once_is_accepted(odometry_run):
    from diagnostic_msgs.msg import DiagnosticStatus

    s = odometry_run["accepted"]
    v = diag_values(s)
    assert s.level == DiagnosticStatus.OK and s.message.startswith("accepted: 2 waypoints"), s
    assert v["frame_id"] == "map" and v["source"] == "guidance/path"


def test_odometry_vessel_ends_on_the_line_with_the_current(odometry_run):
    out, log = odometry_run["out"], odometry_run["log"]
    # The first answer: the vessel at its start, errors in the path frame of
    # the ENU output (ye to port: the NED cross-track error negated).
    t0, n0, e0, xe0, ye0 = log[0]
    assert ye0 == pytest.approx(-cross_track(n0, e0), abs=1e-9)
    _, n, e, xe, ye = log[-1]
    print(f"final: xe {xe:.4f} ye {ye:.4f} m; NED cross-track {cross_track(n, e):.4f} m")
    assert abs(xe) < 0.1 and abs(ye) < 0.1
    assert abs(cross_track(n, e)) < 0.1, "the vessel is on the intended line"
    speed = out.latest["current/speed"].data
    yaw_deg = math.degrees(out.latest["current/direction"].data)
    # ENU yaw of "toward -40 deg NED": 90 - (-40) = 130 deg.
    assert speed == pytest.approx(CURRENT_SPEED, abs=0.01)
    assert wrap_deg(yaw_deg - (90.0 - CURRENT_DIRECTION_DEG)) == pytest.approx(0.0, abs=1.0)


def test_enu_outputs_agree_with_each_other(odometry_run):
    out, stamped = odometry_run["out"], odometry_run["stamped"]
    v = out.latest["current/velocity"]
    assert v.header.frame_id == "map"
    # x East, y North.
    assert v.vector.x == pytest.approx(CURRENT_ENU[0], abs=0.01)
    assert v.vector.y == pytest.approx(CURRENT_ENU[1], abs=0.01)
    assert math.atan2(v.vector.y, v.vector.x) == pytest.approx(out.latest["current/direction"].data, abs=1e-9)
    last = stamped[-1]
    assert last.header.frame_id == "map"
    assert stamp_s(last.header) == pytest.approx(out.sim_time(), abs=1e-9)
    assert quaternion_yaw(last.quaternion) == pytest.approx(out.latest["heading_ref"].data, abs=1e-9)
    # On the line (course 73.3 deg ENU) the heading crabs into the current.
    course = math.atan2(ROUTE_ENU[1][1], ROUTE_ENU[1][0])
    assert wrap_deg(math.degrees(out.latest["heading_ref"].data - course)) != pytest.approx(0.0, abs=1.0)


@pytest.fixture(scope="module")
def navsatfix_run(session):
    """pose_input navsatfix: fixes, an Imu in imu_link (ENU orientation),
    a geodetic route with the datum at its first point; NED outputs."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

    node = session.node
    out = Outputs(session)
    diags = []
    diag_sub = node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    fix = node.create_publisher(NavSatFix, "/vessel/nav/fix", 10)
    imu = node.create_publisher(Imu, "/vessel/nav/imu", 10)
    vel = node.create_publisher(TwistStamped, "/vessel/nav/relative_velocity", 10)
    route = ",".join(f"{c!r}" for p in ROUTE_GEO for c in p)
    guidance = start_guidance(
        DOMAIN,
        "-p", "pose_input:=navsatfix",
        "-p", f"waypoints_geo:=[{route}]",
        "-p", "input_timeout_s:=5.0",
    )
    try:
        session.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in (fix, imu, vel))
            and all(s.get_publisher_count() > 0 for s in out.subs),
            timeout=20.0,
            what="discovery",
        )

        def fix_msg(stamp, v, status=NavSatStatus.STATUS_FIX):
            m = NavSatFix()
            m.header.stamp = stamp
            m.header.frame_id = "gps"
            m.status.status = status
            m.status.service = NavSatStatus.SERVICE_GPS
            m.latitude, m.longitude = ned_to_geo(*v.north_east)
            m.position_covariance = [0.25, 0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 1.0]
            m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
            return m

        def publish_step(t, v):
            stamp = time_msg(t)
            i = Imu()
            i.header.stamp = stamp
            i.header.frame_id = "imu_link"
            i.orientation = yaw_quaternion(v.yaw)
            imu.publish(i)
            vel.publish(through_water_twist(stamp, v.ur))
            fix.publish(fix_msg(stamp, v))

        # NED outputs: the ENU vessel turns the heading into its yaw.
        log = run_lockstep(session, out, publish_step, yaw_of_answer=lambda psi: math.pi / 2 - psi)
        # A fix without a position is dropped and counted.
        no_fix = fix_msg(time_msg(STEPS * DT_S), EnuVessel(), status=NavSatStatus.STATUS_NO_FIX)
        fix.publish(no_fix)
        diags.clear()
        session.spin_until(
            lambda: any(int(diag_values(d.status[0]).get("dropped_no_fix", "0")) >= 1 for d in diags),
            timeout=10.0,
            what="dropped_no_fix in the diagnostics",
        )
        yield {"out": out, "log": log}
    finally:
        node.destroy_subscription(diag_sub)
        for p in (fix, imu, vel):
            node.destroy_publisher(p)
        out.destroy()
        assert guidance.stop() == 0, guidance.output()


def test_navsatfix_vessel_follows_the_geodetic_route(navsatfix_run):
    out, log = navsatfix_run["out"], navsatfix_run["log"]
    _, n0, e0, _, ye0 = log[0]
    # The route's NED frame is the datum's: the first answer's cross-track
    # error is the start's offset from the (0,0)-(60,200) line, to 1 mm.
    assert ye0 == pytest.approx(cross_track(n0, e0), abs=1e-3)
    lat, lon = ned_to_geo(n0, e0)
    assert geo_to_ned(lat, lon) == pytest.approx((n0, e0), abs=1e-9)
    _, n, e, xe, ye = log[-1]
    print(f"final: xe {xe:.4f} ye {ye:.4f} m; cross-track {cross_track(n, e):.4f} m")
    assert abs(xe) < 0.1 and abs(ye) < 0.1 and abs(cross_track(n, e)) < 0.1
    assert out.latest["current/speed"].data == pytest.approx(CURRENT_SPEED, abs=0.01)
    direction_deg = math.degrees(out.latest["current/direction"].data)
    assert wrap_deg(direction_deg - CURRENT_DIRECTION_DEG) == pytest.approx(0.0, abs=1.0)
    assert out.latest["current/velocity"].header.frame_id == "ned"
