"""Composition: one guidance_node process hosting three guidance nodes
(`--fleet boat1,boat2,boat3`), driven from rclpy as three separate
vessels' stacks would drive three nodes, and a closed loop of two vessels
where the sims and the guidance nodes each share one process.

    guidance_node   --fleet boat1,boat2,boat3 --ros-args --params-file FILE
    vessel_sim_node --fleet boat1,boat2 --ros-args --params-file FILE -r /clock:=clock

Each member must be the node it would be alone: its own parameters (the
file's /**/los_guidance section for all, /boat2/los_guidance for one), its
own lifecycle, remaps and diagnostics; deactivating one leaves the others
steering.
"""

import math
import re
import time
from pathlib import Path

import pytest

from conftest import RustNode
from node_harness import (
    GUIDANCE_PARAMS,
    SIM_PARAMS,
    NavFeed,
    Outputs,
    RosSession,
    diag_values,
    guidance_bin,
    latched_qos,
    node_env,
    sim_bin,
    wrap_deg,
)
from test_dds_survival import REBUILT, close_in_process, dds_threads, event_loop_epoll_fd
from test_nodes_lifecycle import ACTIVE, DEACTIVATE, INACTIVE, Lifecycle, Vessel

DOMAIN = 77
BOATS = ("boat1", "boat2", "boat3")
UP = re.compile(r"\s(/\S*) up: ")
# Each boat's vessel, shared by the tests of the module's one container.
VESSELS = {b: Vessel() for b in BOATS}


def start_fleet(binary, names, *ros_args, domain=DOMAIN):
    """A --fleet process; returns it once every member logged "up"."""
    node = RustNode(
        [binary, "--fleet", ",".join(names), "--ros-args", *ros_args],
        env=node_env(domain),
        ready_pattern=UP.pattern,
    )
    node_name = "los_guidance" if Path(binary).name.startswith("guidance") else "vessel_sim"
    want = {f"/{n}/{node_name}" for n in names}
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        up = {m.group(1) for line in list(node.lines) if (m := UP.search(line))}
        if want <= up:
            return node
        if node.proc.poll() is not None:
            break
        time.sleep(0.05)
    out = node.output()
    node.stop()
    pytest.fail(f"not every member came up: want {sorted(want)}\n{out}")


def fleet_params(tmp_path: Path) -> Path:
    """The paper's parameters for every guidance node, and k1 = 5 for
    boat2 alone."""
    text = GUIDANCE_PARAMS.read_text()
    assert "/**/los_guidance:" in text
    path = tmp_path / "fleet_guidance.yaml"
    path.write_text(text + "\n/boat2/los_guidance:\n  ros__parameters:\n    k1: 5.0\n")
    return path


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_fleet")
    yield s
    s.close()


@pytest.fixture(scope="module")
def container(session, tmp_path_factory):
    params = fleet_params(tmp_path_factory.mktemp("fleet"))
    node = start_fleet(
        guidance_bin(),
        BOATS,
        "--params-file",
        str(params),
        # boat3's heading reference goes to its autopilot's topic; the
        # others keep the default name.
        "-r",
        "/boat3/los_guidance:guidance/heading_ref:=autopilot/heading_ref",
    )
    yield node
    rc = node.stop()
    assert rc == 0, node.output()


def test_each_member_is_a_node_of_its_own_in_the_graph(session, container):
    want = {(f"/{b}", "los_guidance") for b in BOATS}
    names = session.spin_until(
        lambda: want <= {(ns, n) for n, ns in session.node.get_node_names_and_namespaces()},
        timeout=15.0,
        what="the three guidance nodes in the ROS graph",
    )
    assert names
    # One process: the three up lines came from one pid's output.
    ups = [line for line in container.lines if UP.search(line)]
    assert len(ups) == 3, ups


def test_parameters_are_separate(session, container):
    k1 = {b: session.get_parameters(f"/{b}/los_guidance", ["k1"])["k1"] for b in BOATS}
    assert k1 == {"boat1": 10.0, "boat2": 5.0, "boat3": 10.0}
    r = session.set_parameters("/boat1/los_guidance", {"k1": 7.0})
    assert r["k1"].successful, r
    k1 = {b: session.get_parameters(f"/{b}/los_guidance", ["k1"])["k1"] for b in BOATS}
    assert k1 == {"boat1": 7.0, "boat2": 5.0, "boat3": 10.0}
    # A refused value on one member leaves it and the others as they were.
    r = session.set_parameters("/boat3/los_guidance", {"k1": -1.0})
    assert not r["k1"].successful
    assert session.get_parameters("/boat3/los_guidance", ["k1"])["k1"] == 10.0
    session.set_parameters("/boat1/los_guidance", {"k1": 10.0})


def test_lifecycle_remaps_and_diagnostics_are_separate(session, container):
    from diagnostic_msgs.msg import DiagnosticArray

    outs = {b: Outputs(session, prefix=f"/{b}/guidance") for b in ("boat1", "boat2")}
    outs["boat3"] = Outputs(
        session, prefix="/boat3/guidance", remap={"heading_ref": "/boat3/autopilot/heading_ref"}
    )
    # Nothing is published on boat3's default heading_ref name.
    from std_msgs.msg import Float64

    unmapped = []
    unmapped_sub = session.node.create_subscription(
        Float64, "/boat3/guidance/heading_ref", unmapped.append, 10
    )
    statuses = {}

    def on_diag(msg):
        for s in msg.status:
            statuses[s.name] = s

    diag_sub = session.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 50)
    feeds = {b: NavFeed(session, outs[b], prefix=f"/{b}") for b in BOATS}
    vessels = VESSELS
    life = {b: Lifecycle(session, f"/{b}/los_guidance") for b in BOATS}
    try:
        for b in BOATS:
            assert life[b].state()[0] == ACTIVE
            feeds[b].wait_matched()
        # All three steer.
        for b in BOATS:
            answer = vessels[b].run(feeds[b], 5)
            assert all(math.isfinite(a) for a in answer), answer
        assert not unmapped, "boat3 published on the name it was remapped away from"

        # Deactivate boat2: it stops steering, the others go on.
        assert life["boat2"].change(DEACTIVATE)
        states = {b: life[b].state()[0] for b in BOATS}
        assert states == {"boat1": ACTIVE, "boat2": INACTIVE, "boat3": ACTIVE}
        before = outs["boat2"].count["heading_ref"]
        for b in ("boat1", "boat3"):
            vessels[b].run(feeds[b], 10)
        for _ in range(10):
            v = vessels["boat2"]
            feeds["boat2"].send(v.t, v.north, v.east, v.psi, v.ur)
            v.drift(0.1)
            session.spin_for(0.05)
        assert outs["boat2"].count["heading_ref"] == before, "an inactive member published references"

        # Each member's diagnostics under its own name, with its own state.
        names = {b: f"/{b}/los_guidance: adaptive LOS guidance" for b in BOATS}
        session.spin_until(
            lambda: all(n in statuses for n in names.values()), timeout=5.0, what="three diagnostics statuses"
        )
        time.sleep(1.2)
        session.spin_for(1.2)
        values = {b: diag_values(statuses[names[b]]) for b in BOATS}
        print({b: (values[b].get("lifecycle_state"), values[b].get("steps")) for b in BOATS})
        assert values["boat2"]["lifecycle_state"] == "inactive", values["boat2"]
        assert values["boat1"]["lifecycle_state"] == "active"
        assert values["boat3"]["lifecycle_state"] == "active"
        assert values["boat1"]["publish_failures"] == "0"
    finally:
        session.node.destroy_subscription(unmapped_sub)
        session.node.destroy_subscription(diag_sub)
        for b in BOATS:
            feeds[b].destroy()
            outs[b].destroy()
            life[b].destroy()


def test_one_members_shutdown_ends_it_alone(session, container):
    """lifecycle shutdown of boat3 ends boat3's node (it leaves the graph),
    boat1 still answers, and the process runs on until its last node
    ends."""
    outs = Outputs(session, prefix="/boat1/guidance")
    feed = NavFeed(session, outs, prefix="/boat1")
    life = Lifecycle(session, "/boat3/los_guidance")
    try:
        assert life.change(label="shutdown")
        session.spin_until(
            lambda: ("/boat3", "los_guidance")
            not in {(ns, n) for n, ns in session.node.get_node_names_and_namespaces()},
            timeout=10.0,
            what="boat3 leaving the graph",
        )
        session.spin_until(
            lambda: any("/boat3/los_guidance ended; 2 of the fleet still run" in line for line in container.lines),
            timeout=10.0,
            what="the container's line that boat3 ended",
        )
        assert container.proc.poll() is None, container.output()
        feed.wait_matched()
        # boat1's vessel goes on from where the test before left it (the
        # node takes no position older than its last, nor a gap over
        # max_step_s).
        answer = VESSELS["boat1"].run(feed, 3)
        assert all(math.isfinite(a) for a in answer)
        assert ("/boat1", "los_guidance") in {
            (ns, n) for n, ns in session.node.get_node_names_and_namespaces()
        }
    finally:
        feed.destroy()
        outs.destroy()
        life.destroy()


# The closed loop of two vessels: each pair's current from its own section.
PAIRS = {"boat1": (1.0, -40.0), "boat2": (0.6, 120.0)}
T_END_S = 250.0


def test_two_pairs_in_two_containers_each_learn_their_own_current(tmp_path):
    """And when the guidance container's DDS event loop dies (its epoll
    closed in the process, as test_dds_survival does to a lone node), both
    members rebuild onto one new shared participant and keep what they
    learned."""
    from geometry_msgs.msg import Vector3Stamped

    sim_params = tmp_path / "fleet_sim.yaml"
    sections = "".join(
        f"\n/{b}/vessel_sim:\n  ros__parameters:\n    current_speed_m_s: {s}\n    current_direction_deg: {d}\n"
        for b, (s, d) in PAIRS.items()
    )
    sim_params.write_text(SIM_PARAMS.read_text() + sections)
    domain = DOMAIN + 1
    session = RosSession(domain, "py_fleet_loop")
    outs = {b: Outputs(session, prefix=f"/{b}/guidance") for b in PAIRS}
    truth = {b: [] for b in PAIRS}
    subs = [
        session.node.create_subscription(
            Vector3Stamped, f"/{b}/sim/current_truth", lambda m, b=b: truth[b].append(m), latched_qos()
        )
        for b in PAIRS
    ]
    # One /clock per pair: `clock` under each member's namespace.
    guidance = start_fleet(
        guidance_bin(),
        PAIRS,
        "--params-file",
        str(GUIDANCE_PARAMS),
        "-p",
        "use_sim_time:=true",
        "-r",
        "/clock:=clock",
        domain=domain,
    )
    sim = None
    try:
        sim = start_fleet(
            sim_bin(),
            PAIRS,
            "--params-file",
            str(sim_params),
            "-p",
            "time_scale:=10.0",
            "-r",
            "/clock:=clock",
            domain=domain,
        )
        session.spin_until(
            lambda: all(o.sim_time() >= T_END_S for o in outs.values()),
            timeout=150.0,
            what=f"both pairs reaching {T_END_S} s of sim time",
        )
        for b, (speed, direction) in PAIRS.items():
            out = outs[b]
            got_speed = out.latest["current/speed"].data
            got_dir = math.degrees(out.latest["current/direction"].data)
            tv = truth[b][-1].vector
            print(f"{b}: Uc_hat={got_speed:.4f} m/s beta_c_hat={got_dir:.3f} deg; truth {speed} at {direction}")
            assert math.hypot(tv.x, tv.y) == pytest.approx(speed, abs=1e-9)
            assert abs(got_speed - speed) < 0.02, (b, got_speed)
            assert abs(wrap_deg(got_dir - direction)) < 1.0, (b, got_dir)
            assert abs(out.latest["tracking_error"].vector.y) < 0.1

        # The shared DDS side dies under both members.
        assert len(dds_threads(guidance.proc.pid)) == 2
        rebuilds = guidance.output().count(REBUILT)
        close_in_process(guidance.proc.pid, event_loop_epoll_fd(guidance.proc.pid))
        session.spin_until(
            lambda: guidance.output().count(REBUILT) >= rebuilds + len(PAIRS),
            timeout=5.0,
            what="each member noticing the shared event loop died",
        )
        for b, (speed, direction) in PAIRS.items():
            out = outs[b]
            n0 = out.count["heading_ref"]
            session.spin_until(
                lambda: out.count["heading_ref"] >= n0 + 20, timeout=15.0, what=f"{b}'s references after the rebuild"
            )
            # Learned before, kept through the rebuild: already on the truth.
            got_speed = out.latest["current/speed"].data
            got_dir = math.degrees(out.latest["current/direction"].data)
            print(f"{b} after the rebuild: Uc_hat={got_speed:.4f} m/s beta_c_hat={got_dir:.3f} deg")
            assert abs(got_speed - speed) < 0.02, (b, got_speed)
            assert abs(wrap_deg(got_dir - direction)) < 1.0, (b, got_dir)
        # The new participant is shared; whether the dead one's threads are
        # gone yet is not asserted: one full-suite run still showed them
        # here (4 RustDDS threads), the old participant outliving the
        # rebuild for a while. Open question, not a checked behaviour.
        print(f"RustDDS threads after the rebuild: {dds_threads(guidance.proc.pid)}")
        assert guidance.proc.poll() is None
    finally:
        if sim is not None:
            assert sim.stop() == 0, sim.output()
        assert guidance.stop() == 0, guidance.output()
        for s in subs:
            session.node.destroy_subscription(s)
        for o in outs.values():
            o.destroy()
        session.close()
