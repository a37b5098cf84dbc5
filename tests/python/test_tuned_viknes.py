"""The tuner's proposal for a second hull, flown over DDS: the Viknes 830
(msg_config/vessels/viknes830.yaml, 8.3 m) in vessel_sim_node with the
hull autopilot the tuner's check used, guidance_node on the file the
tuner wrote for it (msg_config/guidance_viknes830.yaml: `adaptive_los tune
--vessel-file msg_config/vessels/viknes830.yaml --max-current 1.0`), both
on sim time at 30x, observed from rclpy. A straight line East from a
30 m offset in a 1.0 m/s current toward 60 deg (the tuner's strongest).

    guidance_node   --ros-args --params-file msg_config/guidance_viknes830.yaml \\
        -p use_sim_time:=true -p waypoints:=[0.0,0.0,0.0,10000.0]
    vessel_sim_node --ros-args -p vessel_mode:=otter -p vessel_file:=msg_config/vessels/viknes830.yaml \\
        -p time_scale:=30.0 -p hull_heading_natural_freq_rad_s:=0.824 ...
"""

import math
import time

import pytest
import yaml

from conftest import REPO
from node_harness import Outputs, RosSession, start_guidance, start_sim, wrap_deg

DOMAIN = 65
GUIDANCE = REPO / "msg_config" / "guidance_viknes830.yaml"
HULL = REPO / "msg_config" / "vessels" / "viknes830.yaml"
CURRENT_SPEED = 1.0
CURRENT_DIRECTION_DEG = 60.0
T_END_S = 900.0


def check_autopilot():
    """The hull autopilot of the tuner's check for this hull
    (adaptive_los_studies::tune::autopilot_for: the heading loop slowed to
    what the rudder can turn), as the sim node's parameters."""
    inertia = yaml.safe_load(HULL.read_text())["inertia_z_kg_m2"]
    # Rudder: 645 N at 4.15 m aft of CO; I_z about CO (CG at CO), no added mass.
    a_max = 645.0 * 4.15 / inertia
    w = min(2.0, math.sqrt(a_max / 0.2))
    return {
        "hull_heading_natural_freq_rad_s": w,
        "hull_heading_ref_natural_freq_rad_s": 1.0 * w / 2.0,
        "hull_yaw_rate_max_rad_s": 0.26,
        "hull_surge_max_m_s": 9.66,
    }


@pytest.fixture(scope="module")
def viknes_run():
    session = RosSession(DOMAIN, "py_viknes")
    out = Outputs(session)
    guidance = start_guidance(
        DOMAIN, "--params-file", str(GUIDANCE), "-p", "use_sim_time:=true",
        "-p", "waypoints:=[0.0, 0.0, 0.0, 10000.0]",
    )
    sim = None
    try:
        args = ["-p", "vessel_mode:=otter", "-p", f"vessel_file:={HULL}", "-p", "time_scale:=30.0",
                "-p", f"current_speed_m_s:={CURRENT_SPEED}", "-p", f"current_direction_deg:={CURRENT_DIRECTION_DEG}",
                "-p", "start_north_m:=-30.0", "-p", "start_east_m:=0.0", "-p", "start_heading_deg:=90.0",
                "-p", "start_surge_m_s:=4.8"]
        for name, value in check_autopilot().items():
            args += ["-p", f"{name}:={value}"]
        sim = start_sim(DOMAIN, *args)
        t0 = time.monotonic()
        session.spin_until(lambda: out.sim_time() >= T_END_S, timeout=120.0,
                           what=f"sim time reaching {T_END_S} s; got {out.sim_time():.1f} s")
        wall_s = time.monotonic() - t0
        assert sim.stop() == 0, sim.output()
        sim_output, sim = sim.output(), None
        session.spin_for(0.3)
        yield {"out": out, "wall_s": wall_s, "sim_output": sim_output}
    finally:
        if sim is not None:
            sim.stop()
        out.destroy()
        guidance.stop()
        session.close()


@pytest.mark.tier2
def test_the_viknes_on_its_tuned_gains_holds_the_line_and_finds_the_current(viknes_run):
    out = viknes_run["out"]
    te = out.latest["tracking_error"].vector
    speed = out.latest["current/speed"].data
    direction_deg = math.degrees(out.latest["current/direction"].data)
    print(f"Viknes over DDS: {out.sim_time():.1f} s sim in {viknes_run['wall_s']:.1f} s wall; "
          f"xe={te.x:.3e} ye={te.y:.3e} m; Uc_hat={speed:.4f} m/s, beta_c_hat={direction_deg:.2f} deg")
    assert "vessel otter" in viknes_run["sim_output"] and "viknes830" in viknes_run["sim_output"], \
        viknes_run["sim_output"]
    # Offline, the same case ends at ye = -0.028 m, Uc_hat = 0.9998 m/s.
    assert abs(te.x) < 0.1 and abs(te.y) < 0.1, (te.x, te.y)
    assert abs(speed - CURRENT_SPEED) < 0.01, speed
    assert abs(wrap_deg(direction_deg - CURRENT_DIRECTION_DEG)) < 1.0, direction_deg
