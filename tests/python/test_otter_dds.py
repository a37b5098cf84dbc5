"""The Otter over DDS: vessel_sim_node with the 3-DOF hull (`vessel_mode:
otter`) in the Otter scenario's current, guidance_node with the Otter
gains (msg_config/guidance_otter.yaml), both on sim time scaled by 10,
observed from rclpy. The same route and gains as
msg_config/scenarios/otter.yaml offline (tests/otter_route.rs).

    guidance_node   --ros-args --params-file msg_config/guidance_otter.yaml -p use_sim_time:=true
    vessel_sim_node --ros-args -p vessel_mode:=otter -p time_scale:=10.0 -p hull_surge_max_m_s:=2.8 \\
        -p current_speed_m_s:=0.4 -p current_direction_deg:=120.0 \\
        -p start_north_m:=-5.0 -p start_east_m:=-5.0 -p start_heading_deg:=0.0 -p start_surge_m_s:=1.0
"""

import math
import time

import pytest

from conftest import REPO
from node_harness import Outputs, RosSession, start_guidance, start_sim, stamp_s, wrap_deg

DOMAIN = 55
GUIDANCE_OTTER = REPO / "msg_config" / "guidance_otter.yaml"
# msg_config/scenarios/otter.yaml
CURRENT_SPEED = 0.4
CURRENT_DIRECTION_DEG = 120.0
START = {"start_north_m": -5.0, "start_east_m": -5.0, "start_heading_deg": 0.0, "start_surge_m_s": 1.0}
T_END_S = 300.0  # the scenario's duration
STRAIGHT_S = 60.0  # the last 60 s are on the straight final leg


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_otter")
    yield s
    s.close()


@pytest.fixture(scope="module")
def otter_run(session):
    from geometry_msgs.msg import TwistStamped

    out = Outputs(session)
    vel = []  # (stamp s, ur, vr, r) as the sim publishes them
    vel_sub = session.node.create_subscription(
        TwistStamped,
        "/vessel/nav/relative_velocity",
        lambda m: vel.append((stamp_s(m.header), m.twist.linear.x, m.twist.linear.y, m.twist.angular.z)),
        100,
    )
    guidance = start_guidance(DOMAIN, "--params-file", str(GUIDANCE_OTTER), "-p", "use_sim_time:=true")
    sim = None
    try:
        # The scenario's hull autopilot caps surge at 2.8 m/s (the default 2.5).
        sim_args = ["-p", "vessel_mode:=otter", "-p", "time_scale:=10.0", "-p", "hull_surge_max_m_s:=2.8"]
        sim_args += ["-p", f"current_speed_m_s:={CURRENT_SPEED}", "-p", f"current_direction_deg:={CURRENT_DIRECTION_DEG}"]
        for name, value in START.items():
            sim_args += ["-p", f"{name}:={value}"]
        sim = start_sim(DOMAIN, *sim_args)
        t0 = time.monotonic()
        session.spin_until(
            lambda: out.sim_time() >= T_END_S,
            timeout=180.0,
            what=f"sim time (tracking_error stamp) reaching {T_END_S} s; got {out.sim_time():.2f} s",
        )
        wall_s = time.monotonic() - t0
        assert sim.stop() == 0, sim.output()
        sim_output = sim.output()
        sim = None
        session.spin_for(0.3)
        yield {"out": out, "vel": vel, "wall_s": wall_s, "sim_output": sim_output}
    finally:
        session.node.destroy_subscription(vel_sub)
        if sim is not None:
            sim.stop()
        out.destroy()
        guidance.stop()


def test_otter_tracks_the_route_and_finds_the_current_over_dds(otter_run):
    out, vel = otter_run["out"], otter_run["vel"]
    t_end = out.sim_time()
    te = out.latest["tracking_error"].vector
    speed = out.latest["current/speed"].data
    direction_deg = math.degrees(out.latest["current/direction"].data)
    assert vel, "no nav/relative_velocity received"
    max_vr_t, _, max_vr, _ = max(vel, key=lambda s: abs(s[2]))
    max_vr = abs(max_vr)
    max_r = max(abs(s[3]) for s in vel)
    straight = [abs(s[2]) for s in vel if s[0] > T_END_S - STRAIGHT_S]
    max_vr_straight = max(straight) if straight else float("nan")
    max_ur = max(s[1] for s in vel)
    print(
        f"Otter over DDS: t={t_end:.2f} s sim in {otter_run['wall_s']:.1f} s wall; "
        f"xe={te.x:.3e} ye={te.y:.3e} m; Uc_hat={speed:.5f} m/s ({(speed - CURRENT_SPEED) / CURRENT_SPEED:+.3%}) "
        f"beta_c_hat={direction_deg:.3f} deg ({wrap_deg(direction_deg - CURRENT_DIRECTION_DEG):+.3f}); "
        f"max |vr|={max_vr:.3f} m/s at t={max_vr_t:.1f} s, {max_vr_straight:.4f} m/s in the last {STRAIGHT_S:.0f} s; "
        f"max |r|={max_r:.3f} rad/s; max ur={max_ur:.3f} m/s; "
        f"{out.count['tracking_error']} tracking_error, {len(vel)} relative_velocity msgs"
    )
    assert " up: vessel otter" in otter_run["sim_output"], otter_run["sim_output"]
    assert t_end >= T_END_S
    assert abs(te.x) < 0.1, f"xe = {te.x} m at the end"
    assert abs(te.y) < 0.1, f"ye = {te.y} m at the end"
    assert abs(speed - CURRENT_SPEED) < 0.01 * CURRENT_SPEED, f"Uc_hat = {speed}"
    assert abs(wrap_deg(direction_deg - CURRENT_DIRECTION_DEG)) < 1.0, f"beta_c_hat = {direction_deg} deg"
    # The hull sways in the turns (the autopilot vessel never does) and
    # stops swaying on the straight final leg.
    assert max_vr > 0.1, f"max |vr| = {max_vr} m/s"
    assert max_vr_straight < 0.05, f"max |vr| on the final leg = {max_vr_straight} m/s"
    # The sim's ur stays inside the hull's top speed.
    assert max_ur < 3.09
    # Best-effort subscriptions may drop a sample now and then; not many.
    assert out.count["tracking_error"] >= 0.95 * (T_END_S / 0.05)
