"""Namespace change and topic remap end to end: both nodes under /boat2,
the heading reference remapped to /autopilot/psi_ref (absolute form on the
guidance node, relative form on the sim), closed loop over DDS.

    guidance_node   --ros-args -r __ns:=/boat2 -r /boat2/guidance/heading_ref:=/autopilot/psi_ref -p use_sim_time:=true
    vessel_sim_node --ros-args -r __ns:=/boat2 -r guidance/heading_ref:=/autopilot/psi_ref -p time_scale:=10.0
"""

import math
import time

import pytest

from node_harness import (
    CURRENT_DIRECTION_DEG,
    CURRENT_SPEED,
    Outputs,
    RosSession,
    start_guidance,
    start_sim,
    wrap_deg,
)

DOMAIN = 45
T_END_S = 100.0
PSI_REF = "/autopilot/psi_ref"


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_remap")
    yield s
    s.close()


@pytest.fixture(scope="module")
def boat2(session):
    from rcl_interfaces.msg import Log

    rosout = []
    rosout_sub = session.node.create_subscription(Log, "/rosout", rosout.append, 100)
    out = Outputs(session, prefix="/boat2/guidance", remap={"heading_ref": PSI_REF})
    guidance = start_guidance(
        DOMAIN,
        "-r", "__ns:=/boat2",
        "-r", f"/boat2/guidance/heading_ref:={PSI_REF}",
        "-p", "use_sim_time:=true",
        expect_fqn="/boat2/los_guidance",
    )
    sim = None
    try:
        sim = start_sim(
            DOMAIN,
            "-r", "__ns:=/boat2",
            "-r", f"guidance/heading_ref:={PSI_REF}",
            "-p", "time_scale:=10.0",
            expect_fqn="/boat2/vessel_sim",
        )
        t0 = time.monotonic()
        session.spin_until(
            lambda: out.sim_time() >= T_END_S,
            timeout=80.0,
            what=f"sim time on /boat2/guidance/tracking_error reaching {T_END_S} s (got {out.sim_time():.2f})",
        )
        wall_s = time.monotonic() - t0
        graph = {
            "topics": dict(session.node.get_topic_names_and_types()),
            "nodes": set(session.node.get_node_names_and_namespaces()),
            "publishers": {
                t: session.node.count_publishers(t)
                for t in (
                    PSI_REF,
                    "/boat2/guidance/heading_ref",
                    "/vessel/guidance/heading_ref",
                    "/boat2/guidance/surge_ref",
                    "/boat2/nav/position",
                )
            },
        }
        yield {"out": out, "wall_s": wall_s, "graph": graph, "rosout": rosout}
    finally:
        session.node.destroy_subscription(rosout_sub)
        if sim is not None:
            sim.stop()
        out.destroy()
        guidance.stop()


def test_closed_loop_converges_under_boat2(boat2):
    out = boat2["out"]
    speed = out.latest["current/speed"].data
    direction_deg = math.degrees(out.latest["current/direction"].data)
    ye = out.latest["tracking_error"].vector.y
    print(
        f"/boat2: t={out.sim_time():.2f} s sim in {boat2['wall_s']:.1f} s wall; Uc_hat={speed:.6f} "
        f"beta_c_hat={direction_deg:.4f} deg ye={ye:.3e}; {out.count['heading_ref']} msgs on {PSI_REF}"
    )
    assert abs(speed - CURRENT_SPEED) < 0.05, f"Uc_hat = {speed}"
    assert abs(wrap_deg(direction_deg - CURRENT_DIRECTION_DEG)) < 2.0, f"beta_c_hat = {direction_deg}"
    assert abs(ye) < 0.1, f"ye = {ye}"


def test_remapped_heading_ref_is_where_the_sim_listens(boat2):
    """The loop only closes if the sim receives psi_d on /autopilot/psi_ref;
    rclpy sees it there, and nothing on the default names."""
    out, graph = boat2["out"], boat2["graph"]
    print(f"graph: publishers {graph['publishers']}; nodes {sorted(graph['nodes'])}")
    assert out.count["heading_ref"] >= 0.9 * T_END_S / 0.05, f"{out.count['heading_ref']} messages on {PSI_REF}"
    assert -math.pi < out.latest["heading_ref"].data <= math.pi
    assert graph["topics"].get(PSI_REF) == ["std_msgs/msg/Float64"]
    assert graph["publishers"][PSI_REF] == 1
    assert graph["publishers"]["/boat2/guidance/heading_ref"] == 0
    assert graph["publishers"]["/vessel/guidance/heading_ref"] == 0
    assert graph["publishers"]["/boat2/guidance/surge_ref"] == 1
    assert graph["publishers"]["/boat2/nav/position"] == 1
    assert not [t for t in graph["topics"] if t.startswith("/vessel/")], sorted(graph["topics"])
    assert ("los_guidance", "/boat2") in graph["nodes"]
    assert ("vessel_sim", "/boat2") in graph["nodes"]


def test_rosout_logger_names_are_fully_qualified(boat2):
    """/rosout names the logger <namespace>.<node>, as rcl does, so the
    lines of two boats' guidance nodes can be told apart."""
    names = {m.name for m in boat2["rosout"]}
    print(f"/rosout logger names: {sorted(names)}")
    ours = {n for n in names if n.endswith("los_guidance") or n.endswith("vessel_sim")}
    assert "boat2.los_guidance" in ours, names
    assert ours <= {"boat2.los_guidance", "boat2.vessel_sim"}, ours
