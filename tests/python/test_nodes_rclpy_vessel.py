"""rclpy as the vessel stack: our own vessel model (not vessel_sim_node)
closes the loop with guidance_node in lockstep.

The model is the paper's Remark 1 with a one-step delay: over each
dt = 0.05 s of simulated time the vessel holds the heading and surge
speed the guidance node answered at the start of the step (vr = 0), and
drifts with a current of 1 m/s toward -40 deg:

    x' = ur cos psi - vr sin psi + Vx,   y' = ur sin psi + vr cos psi + Vy

integrated exactly (the velocities are constant over a step). Each step
publishes heading, relative velocity and then position (stamped with the
simulated time), waits for heading_ref, surge_ref and the tracking_error
stamped with that time, and integrates. The guidance node runs on wall
clock here (one step per position message, dt from the stamps).
"""

import math
import time

import pytest

from node_harness import (
    CURRENT_DIRECTION_DEG,
    CURRENT_SPEED,
    GAMMA_P,
    VX,
    VY,
    cross_track,
    GUIDANCE_NODE,
    NavFeed,
    Outputs,
    RosSession,
    diag_values,
    start_guidance,
    stamp_s,
    wrap_deg,
)

DOMAIN = 42
DT_S = 0.05
STEPS = 4000  # 200 s of simulated time
START = (-20.0, 10.0, 0.0)  # north, east, heading (rad)
START_SURGE = 5.0
DIAG_KEYS = (
    "theta_x_hat_m_s",
    "theta_y_hat_m_s",
    "xe_hat_m",
    "ye_hat_m",
    "alpha_x_m_s",
    "alpha_y_m",
    "active_segment",
    "position_age_s",
    "heading_age_s",
    "relative_velocity_age_s",
    "step_rate_hz",
    "converged",
)



@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_vessel_stack")
    yield s
    s.close()


@pytest.fixture(scope="module")
def lockstep(session):
    from diagnostic_msgs.msg import DiagnosticArray

    node = session.node
    out = Outputs(session)
    diags = []
    diag_sub = node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    feed = NavFeed(session, out)
    guidance = start_guidance(DOMAIN, "-p", "input_timeout_s:=5.0")
    try:
        feed.wait_matched()
        north, east, psi = START
        ur, vr = START_SURGE, 0.0
        log = []  # per step: t, north, east, psi, ur, psi_d, u_rd, xe, ye
        diags_during = []
        t_wall0 = time.monotonic()
        for k in range(STEPS):
            t = k * DT_S
            psi_d, u_rd, xe, ye = feed.step(t, north, east, psi, ur, vr)
            log.append((t, north, east, psi, ur, psi_d, u_rd, xe, ye))
            if diags:
                diags_during.append(diags[-1])
            # One-step delay: the answer is held over the next dt.
            psi, ur = psi_d, u_rd
            north += DT_S * (ur * math.cos(psi) - vr * math.sin(psi) + VX)
            east += DT_S * (ur * math.sin(psi) + vr * math.cos(psi) + VY)
        wall_s = time.monotonic() - t_wall0
        # One more diagnostics message after the last step (1 Hz timer).
        n = len(diags)
        session.spin_until(lambda: len(diags) > n, timeout=5.0, what="a /diagnostics message after the run")
        yield {
            "out": out,
            "log": log,
            "resent": feed.resent,
            "wall_s": wall_s,
            "diags_during": diags_during,
            "final_diag": diags[-1],
            "guidance": guidance,
        }
    finally:
        node.destroy_subscription(diag_sub)
        feed.destroy()
        out.destroy()
        guidance.stop()


def test_lockstep_converges(lockstep):
    log, out = lockstep["log"], lockstep["out"]
    t, north, east, psi, ur, psi_d, u_rd, xe, ye = log[-1]
    speed = out.latest["current/speed"].data
    direction_deg = math.degrees(out.latest["current/direction"].data)
    print(
        f"rclpy vessel: {len(log)} steps ({t + DT_S:.1f} s sim) in {lockstep['wall_s']:.1f} s wall "
        f"({1e3 * lockstep['wall_s'] / len(log):.2f} ms/step), {lockstep['resent']} re-sent; final "
        f"Uc_hat={speed:.6f} beta_c_hat={direction_deg:.4f} deg xe={xe:.3e} ye={ye:.3e} "
        f"u_rd={u_rd:.5f} psi_d={math.degrees(psi_d):.4f} deg"
    )
    # Re-sends are rare (best-effort on loopback); a systematic need means
    # messages are lost.
    assert lockstep["resent"] < 0.01 * len(log), f"{lockstep['resent']} steps had to be re-sent"

    # Our own cross-track error, from the vessel position we sent, equals
    # the node's: the node reads point.x as North and point.y as East.
    for row in log[:: len(log) // 50]:
        assert row[8] == pytest.approx(cross_track(row[1], row[2]), abs=1e-6)

    assert abs(ye) < 0.1 and abs(xe) < 0.1, f"final xe, ye = {xe}, {ye}"
    assert abs(speed - CURRENT_SPEED) < 0.02, f"Uc_hat = {speed}"
    assert abs(wrap_deg(direction_deg - CURRENT_DIRECTION_DEG)) < 1.0, f"beta_c_hat = {direction_deg} deg"

    # Analytic steady state on the line (paper Section VI): the water
    # velocity Ut (cos gamma_p, sin gamma_p) - (Vx, Vy) has length u_rd and
    # direction psi_d.
    wn, we = 5.0 * math.cos(GAMMA_P) - VX, 5.0 * math.sin(GAMMA_P) - VY
    assert u_rd == pytest.approx(math.hypot(wn, we), abs=0.01), "u_rd vs the analytic 5.4732 m/s"
    assert math.degrees(psi_d) == pytest.approx(math.degrees(math.atan2(we, wn)), abs=0.1)
    # Ground track: course = gamma_p once converged.
    prev = log[-21]
    course = math.degrees(math.atan2(east - prev[2], north - prev[1]))
    assert course == pytest.approx(math.degrees(GAMMA_P), abs=0.05)

    # Converged, not passing through: the last 20 s all within the bounds.
    tail = log[-int(20.0 / DT_S):]
    assert max(abs(r[8]) for r in tail) < 0.1
    tail_v = [(x, y) for ts, x, y in out.history["current/velocity"] if ts >= t - 20.0]
    assert len(tail_v) == len(tail)
    assert max(abs(math.hypot(x, y) - CURRENT_SPEED) for x, y in tail_v) < 0.02
    assert max(abs(wrap_deg(math.degrees(math.atan2(y, x)) - CURRENT_DIRECTION_DEG)) for x, y in tail_v) < 1.0


def test_output_topics_have_documented_types(lockstep):
    from geometry_msgs.msg import Vector3Stamped
    from std_msgs.msg import Float64

    out, log = lockstep["out"], lockstep["log"]
    t_last = log[-1][0]
    for name in ("heading_ref", "surge_ref", "current/speed", "current/direction"):
        assert isinstance(out.latest[name], Float64), name
    for name in ("current/velocity", "tracking_error"):
        msg = out.latest[name]
        assert isinstance(msg, Vector3Stamped), name
        assert msg.header.frame_id == "ned", name
        assert stamp_s(msg.header) == pytest.approx(t_last, abs=1e-6), f"{name} stamp = position stamp"
        assert msg.vector.z == 0.0
    # One answer per step on each output.
    for name in Outputs.TOPICS:
        assert out.count[name] == len(log), f"{name}: {out.count[name]} messages for {len(log)} steps"
    # speed/direction/velocity are one estimate.
    v = out.latest["current/velocity"].vector
    assert math.hypot(v.x, v.y) == pytest.approx(out.latest["current/speed"].data, abs=1e-9)
    assert math.atan2(v.y, v.x) == pytest.approx(out.latest["current/direction"].data, abs=1e-9)
    assert -math.pi < out.latest["heading_ref"].data <= math.pi


def test_diagnostics(lockstep):
    from diagnostic_msgs.msg import DiagnosticStatus

    during = lockstep["diags_during"]
    assert len(during) >= 1, "no /diagnostics while the loop ran"
    last = lockstep["final_diag"]
    log, out = lockstep["log"], lockstep["out"]
    assert len(last.status) == 1
    st = last.status[0]
    values = diag_values(st)
    print(f"diagnostics: level={st.level!r} name={st.name!r} message={st.message!r}")
    print("  " + ", ".join(f"{k}={v}" for k, v in values.items()))
    assert st.name.startswith(GUIDANCE_NODE), st.name
    missing = [k for k in DIAG_KEYS if k not in values]
    assert not missing, f"diagnostics lack {missing}: {sorted(values)}"
    assert st.level == DiagnosticStatus.OK, (st.level, st.message)
    assert "converged" in st.message, st.message
    assert values["converged"] == "true"
    assert values["active_segment"] == "0"

    # The internal state matches the published outputs of the last step
    # (the report describes the last step; 6 decimals).
    t, north, east, psi, ur, psi_d, u_rd, xe, ye = log[-1]
    assert float(values["xe_m"]) == pytest.approx(xe, abs=2e-6)
    assert float(values["ye_m"]) == pytest.approx(ye, abs=2e-6)
    assert float(values["u_rd_m_s"]) == pytest.approx(u_rd, abs=2e-6)
    assert float(values["psi_d_rad"]) == pytest.approx(psi_d, abs=2e-6)
    # theta_hat = Uc (cos, sin)(beta_c - gamma_p): the current in the path frame.
    rel = math.radians(CURRENT_DIRECTION_DEG) - GAMMA_P
    assert float(values["theta_x_hat_m_s"]) == pytest.approx(CURRENT_SPEED * math.cos(rel), abs=0.01)
    assert float(values["theta_y_hat_m_s"]) == pytest.approx(CURRENT_SPEED * math.sin(rel), abs=0.01)
    assert float(values["alpha_x_m_s"]) == pytest.approx(-float(values["theta_x_hat_m_s"]), abs=2e-6)
    # eqs. (26)-(27): alpha_y = Delta s / sqrt(1 - s^2), s = theta_y_hat / Ur, Ur = ur (vr = 0).
    s = float(values["theta_y_hat_m_s"]) / ur
    assert float(values["alpha_y_m"]) == pytest.approx(50.0 * s / math.sqrt(1 - s * s), abs=1e-4)
    # Observer estimates track the measured errors.
    assert float(values["xe_hat_m"]) == pytest.approx(xe, abs=0.01)
    assert float(values["ye_hat_m"]) == pytest.approx(ye, abs=0.01)
    for k in ("current_speed_m_s", "current_direction_rad"):
        assert k in values
    assert float(values["current_speed_m_s"]) == pytest.approx(out.latest["current/speed"].data, abs=2e-6)

    # Input ages and step rate while the loop was running (wall clock).
    d = during[-1].status[0]
    dv = diag_values(d)
    ages = {k: float(dv[f"{k}_age_s"]) for k in ("position", "heading", "relative_velocity")}
    rate = float(dv["step_rate_hz"])
    print(f"  during the run: level={d.level!r} message={d.message!r} ages={ages} step_rate_hz={rate}")
    assert all(0.0 <= a < 1.0 for a in ages.values()), ages
    steps_per_s = len(log) / lockstep["wall_s"]
    assert 0.3 * steps_per_s < rate < 3.0 * steps_per_s, f"step_rate_hz {rate} vs {steps_per_s:.1f} steps/s"
    assert int(values["steps"]) == len(log)
    # A re-sent step the node had already answered is rejected (same stamp).
    assert int(values["rejected_messages"]) <= lockstep["resent"]
