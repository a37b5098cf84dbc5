"""The over-ground pitfall, over DDS: vessel_sim_node stands in for a REP
105 stack (publish_odometry), guidance_node reads its Odometry pose
(pose_input odometry).

- Fed the Odometry's twist (velocity over ground) as the relative
  velocity, through an rclpy relay, the node says so on /diagnostics: a
  WARN naming the cause, within 90 s of simulated time.
- Fed the sim's true through-water velocity, with sensor noise, over the
  whole Section VI run (250 s), it never warns.

    vessel_sim_node --ros-args -p publish_odometry:=true -p time_scale:=10.0 ...
    guidance_node --ros-args -p pose_input:=odometry -p use_sim_time:=true
"""

import pytest

from node_harness import (
    RosSession,
    diag_values,
    start_guidance,
    start_sim,
)

DOMAIN = 54
NOISE = ("-p", "position_noise_std_m:=0.3", "-p", "heading_noise_std_rad:=0.01", "-p", "velocity_noise_std_m_s:=0.05")


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_through_water")
    yield s
    s.close()


class Diagnostics:
    def __init__(self, session):
        from diagnostic_msgs.msg import DiagnosticArray

        self.session = session
        self.got = []
        self.sub = session.node.create_subscription(
            DiagnosticArray, "/diagnostics", lambda m: self.got.extend(m.status), 50
        )

    def guidance(self):
        return [s for s in self.got if s.name.endswith("adaptive LOS guidance")]

    def destroy(self):
        self.session.node.destroy_subscription(self.sub)


def sim_time_of(status):
    return float(diag_values(status).get("path_time_s", "0"))


def test_odometry_twist_fed_as_relative_velocity_is_named(session):
    from geometry_msgs.msg import TwistStamped
    from nav_msgs.msg import Odometry

    node = session.node
    diags = Diagnostics(session)
    relay_pub = node.create_publisher(TwistStamped, "/vessel/nav/odom_twist", 10)

    def relay(o):
        # The mistake: Odometry's twist (over ground, in child_frame_id)
        # republished as if it were through the water.
        t = TwistStamped()
        t.header.stamp = o.header.stamp
        t.header.frame_id = o.child_frame_id
        t.twist = o.twist.twist
        relay_pub.publish(t)

    relay_sub = node.create_subscription(Odometry, "/vessel/nav/odometry", relay, 50)
    # The follow check's surge tolerance opened wide: the vessel is known
    # to make u_rd through the water (the sim's autopilot does). By default
    # the over-ground twist's shortfall against u_rd reads as a slow hull
    # instead (the README's "Over-ground is not through-the-water").
    guidance = start_guidance(
        DOMAIN,
        "-p", "pose_input:=odometry",
        "-p", "use_sim_time:=true",
        "-p", "follow_surge_tol_m_s:=10.0",
        "-r", "/vessel/nav/relative_velocity:=/vessel/nav/odom_twist",
    )
    sim = start_sim(DOMAIN, "-p", "publish_odometry:=true", "-p", "time_scale:=5.0", *NOISE)
    try:
        def warned():
            for s in diags.guidance():
                if diag_values(s).get("through_water_check") == "over_ground":
                    return s
            return None

        status = session.spin_until(warned, timeout=60.0, what="the through-water WARN")
        print(f"WARN at particle time {sim_time_of(status):.1f} s: {status.message}")
        assert status.level == b"\x01"
        assert "velocity over ground" in status.message
        assert "Odometry twist" in status.message
    finally:
        assert sim.stop() == 0, sim.output()
        assert guidance.stop() == 0, guidance.output()
        node.destroy_subscription(relay_sub)
        node.destroy_publisher(relay_pub)
        diags.destroy()


@pytest.mark.tier2
def test_a_true_feed_with_noise_never_warns_over_section_vi(session):
    diags = Diagnostics(session)
    guidance = start_guidance(DOMAIN, "-p", "pose_input:=odometry", "-p", "use_sim_time:=true")
    sim = start_sim(DOMAIN, "-p", "publish_odometry:=true", "-p", "time_scale:=10.0", *NOISE)
    try:
        session.spin_until(
            lambda: any(sim_time_of(s) >= 250.0 for s in diags.guidance()),
            timeout=60.0,
            what="250 s of the Section VI run",
        )
        seen = diags.guidance()
        checks = [diag_values(s).get("through_water_check") for s in seen]
        print(f"{len(seen)} reports, through_water_check: {sorted(set(checks))}")
        assert not any("through-water" in s.message for s in seen), [s.message for s in seen]
        assert checks[-1] == "ok"
        residual = max(float(diag_values(s).get("through_water_residual_m_s", "0")) for s in seen[len(seen) // 2:])
        print(f"largest residual over the second half: {residual:.3f} m/s")
        assert residual < 0.15
    finally:
        assert sim.stop() == 0, sim.output()
        assert guidance.stop() == 0, guidance.output()
        diags.destroy()
