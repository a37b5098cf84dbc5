"""SROS2 (the `security` feature): sim + guidance on DDS Security with the
keystore of launch_scripts/sros2_keystore.py (ROS_SECURITY_STRATEGY=Enforce),
watched by a monitor that holds the read-only /vessel/monitor enclave
(examples/sros2_probe.rs). Meanwhile:

* an rclpy participant without credentials (the PyPI Fast DDS has no
  security plugins) publishes false positions and calls set_parameters to
  move the waypoints: it sees none of the secure topics or nodes, the loop
  converges on the Section VI path as without it, its positions reach no
  one, and its set_parameters finds no service;
* a participant with a foreign CA's keystore, whose permissions (signed by
  that CA) let it read the estimate and publish positions, is not
  authenticated: it reads nothing, moves nothing;
* the monitor itself, asked to publish positions, is refused by its own
  permissions (a grant without nav/position).

The loop runs on the sim's /clock, and the monitor reads the node's
latched guidance/path_status. Apart from it: a planner holding
/vessel/planner sends a path and reads its status, and a monitor started
after the node gets the latest one.
"""

import math
import os
import re
import subprocess
import sys
import time

import pytest

from conftest import BIN_DIR, REPO, RustNode
from node_harness import (
    GUIDANCE_PARAMS,
    CURRENT_DIRECTION_DEG,
    CURRENT_SPEED,
    GUIDANCE_NODE,
    SECTION_VI,
    SIM_NODE,
    UP_PATTERN,
    RosSession,
    cross_track,
    guidance_bin,
    node_env,
    sim_bin,
    wrap_deg,
)

DOMAIN = 73
PATH_DOMAIN = 75  # test_a_planner_path_over_sros2, away from the module's loop
T_END_S = 250.0
WINDOW_S = 20.0
KEYSTORE_SCRIPT = REPO / "launch_scripts" / "sros2_keystore.py"
PROBE_BIN = BIN_DIR / "examples" / "sros2_probe"
FALSE_NORTH = 1000.0  # the intruders' positions: 1 km off


# The foreign CA's policy: whoever holds that CA grants itself what it
# likes, here the monitor's reading and the sensors' writing.
FOREIGN_POLICY = """<policy version="0.2.0"><enclaves><enclave path="/vessel/monitor"><profiles>
  <profile ns="/vessel" node="monitor">
    <topics subscribe="ALLOW"><topic>guidance/current/speed</topic><topic>guidance/current/direction</topic>
      <topic>guidance/tracking_error</topic><topic>nav/position</topic><topic>/clock</topic></topics>
    <topics publish="ALLOW"><topic>nav/position</topic><topic>/rosout</topic><topic>/parameter_events</topic></topics>
  </profile></profiles></enclave></enclaves></policy>
"""


def make_keystore(path, policy=None):
    argv = [sys.executable, str(KEYSTORE_SCRIPT), str(path), "--domain", f"{DOMAIN},{PATH_DOMAIN}"]
    if policy:
        argv += ["--policy", str(policy)]
    r = subprocess.run(argv, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return path


def secure_env(keystore, domain=DOMAIN, **extra):
    return node_env(
        domain,
        ROS_SECURITY_ENABLE="true",
        ROS_SECURITY_STRATEGY="Enforce",
        ROS_SECURITY_KEYSTORE=keystore,
        **extra,
    )


def start_secure(binary, keystore, enclave, *ros_args, domain=DOMAIN):
    node = RustNode(
        [binary, "--ros-args", "--enclave", enclave, *ros_args],
        env=secure_env(keystore, domain),
        ready_pattern=UP_PATTERN,
    )
    assert "DDS Security on, enclave " + enclave in node.output(), node.output()
    return node


def start_probe(keystore, *args, domain=DOMAIN, enclave="/vessel/monitor"):
    if not PROBE_BIN.exists():
        pytest.fail(f"{PROBE_BIN} not built: cargo build --release --features security --examples")
    return RustNode([str(PROBE_BIN), "--ros-args", "--enclave", enclave, "--", *args],
                    env=secure_env(keystore, domain))


def probe_lines(probe, kind):
    return [list(map(float, line.split()[1:])) for line in probe.lines if line.startswith(kind + " ")]


@pytest.fixture(scope="module")
def keystores(tmp_path_factory):
    base = tmp_path_factory.mktemp("sros2")
    (base / "foreign_policy.xml").write_text(FOREIGN_POLICY)
    return make_keystore(base / "keystore"), make_keystore(base / "foreign", base / "foreign_policy.xml")


@pytest.fixture(scope="module")
def secure_loop(keystores):
    from geometry_msgs.msg import PointStamped

    ks, foreign = keystores
    session = RosSession(DOMAIN, "intruder")
    fake = session.node.create_publisher(PointStamped, "/vessel/nav/position", 10)
    procs = []
    try:
        monitor = start_probe(ks, "--publish-position")
        procs.append(monitor)
        rogue = start_probe(foreign, "--publish-position")
        procs.append(rogue)
        # On sim time: its /clock reader and ros2-client's own are two
        # readers of one secure topic in one participant, which RustDDS
        # 0.15.1's crypto could not key (crates/rustdds, PATCHES.md,
        # shared-remote-endpoint-handle).
        guidance = start_secure(
            guidance_bin(), ks, GUIDANCE_NODE, "--params-file", str(GUIDANCE_PARAMS), "-p", "use_sim_time:=true"
        )
        procs.append(guidance)
        if "no DDS Security" in guidance.output():
            pytest.fail("binaries built without --features security")
        sim = start_secure(sim_bin(), ks, SIM_NODE, "-p", "time_scale:=10.0")
        procs.append(sim)
        t0 = time.monotonic()

        def sim_time():
            # The stamp of the newest tracking_error the monitor printed.
            for line in reversed(monitor.lines):
                if line.startswith("tracking_error "):
                    return float(line.split()[1])
            return 0.0

        k = 0

        def intrude():
            nonlocal k
            k += 1
            m = PointStamped()
            m.header.frame_id = "ned"
            m.header.stamp.sec = k
            m.point.x, m.point.y = FALSE_NORTH + k, -FALSE_NORTH
            fake.publish(m)

        # The intruder's set_parameters, sent at once and left to find a server.
        from rcl_interfaces.srv import SetParameters

        from node_harness import make_parameter

        client = session.node.create_client(SetParameters, f"{GUIDANCE_NODE}/set_parameters")
        request = SetParameters.Request(parameters=[make_parameter("waypoints", [0.0, 0.0, -500.0, 0.0])])
        future = client.call_async(request)
        session.spin_until(lambda: sim_time() >= T_END_S, timeout=150.0, step=intrude,
                           what=f"sim time reaching {T_END_S} s seen by the secure monitor, got {sim_time():.1f}")
        wall_s = time.monotonic() - t0
        graph = {
            "topics": [n for n, _ in session.node.get_topic_names_and_types()],
            "nodes": session.node.get_node_names_and_namespaces(),
            "service_ready": client.service_is_ready(),
            "answered": future.done(),
        }
        yield {"monitor": monitor, "rogue": rogue, "guidance": guidance, "sim": sim, "graph": graph,
               "wall_s": wall_s, "intruder_sent": k}
    finally:
        for p in reversed(procs):
            p.stop()
        session.close()


def test_secure_closed_loop_converges(secure_loop):
    m = secure_loop["monitor"]
    errors = probe_lines(m, "tracking_error")
    speed = probe_lines(m, "speed")[-1][0]
    direction_deg = math.degrees(probe_lines(m, "direction")[-1][0])
    t_end, xe, ye = errors[-1]
    print(f"secure closed loop: t={t_end:.2f} s sim in {secure_loop['wall_s']:.1f} s wall; "
          f"Uc_hat={speed:.6f} m/s beta_c_hat={direction_deg:.4f} deg xe={xe:.3e} ye={ye:.3e} m; "
          f"{len(errors)} tracking_error samples")
    assert abs(speed - CURRENT_SPEED) < 0.02, f"Uc_hat = {speed}"
    assert abs(wrap_deg(direction_deg - CURRENT_DIRECTION_DEG)) < 1.0
    assert abs(xe) < 0.1 and abs(ye) < 0.1
    worst_ye = max(abs(y) for t, _, y in errors if t >= t_end - WINDOW_S)
    assert worst_ye < 0.1
    stamps = [t for t, _, _ in errors]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    # 95 % of the steps from the first answer on: the DDS Security
    # handshake before it takes 1-3 s of wall time on this machine (12-30 s
    # of sim time at 10x), which is RustDDS's, not the loop's.
    expected = (T_END_S - stamps[0]) / 0.05
    assert len(stamps) >= 0.95 * expected, f"{len(stamps)} steps answered of {expected:.0f} from {stamps[0]:.2f} s"
    # On use_sim_time the node publishes no reference before a /clock has
    # reached it, so the answers above are the clock's too; its writer keyed
    # both of the node's /clock readers.
    assert "already associated" not in secure_loop["sim"].output()


def test_intruder_without_credentials_sees_and_moves_nothing(secure_loop):
    g = secure_loop["graph"]
    print("intruder sees topics:", g["topics"], "nodes:", g["nodes"])
    assert secure_loop["intruder_sent"] > 200, "the intruder hardly published"
    # Nothing of the secure graph: only what rclpy itself made.
    assert not [t for t in g["topics"] if t.startswith("/vessel/guidance") or t == "/vessel/sim/current_truth"]
    assert ("los_guidance", "/vessel") not in g["nodes"] and ("vessel_sim", "/vessel") not in g["nodes"]
    # set_parameters never found the node.
    assert not g["service_ready"] and not g["answered"]
    # The positions the vessel's own nodes exchanged: none of the intruder's,
    # and the track is the Section VI path (the waypoints did not move).
    positions = probe_lines(secure_loop["monitor"], "position")
    # From the monitor's first position on (after its handshake).
    assert len(positions) >= 0.95 * ((T_END_S - positions[0][0]) / 0.05), (len(positions), positions[0][0])
    assert max(n for _, n, _ in positions) < FALSE_NORTH / 2
    t_end = positions[-1][0]
    last = [abs(cross_track(n, e)) for t, n, e in positions if t >= t_end - WINDOW_S]
    print(f"last {WINDOW_S} s: max |ye| about the Section VI path {max(last):.2e} m")
    assert max(last) < 0.1
    assert SECTION_VI["waypoints"] == [0.0, 0.0, 60.0, 200.0]


def test_foreign_ca_participant_is_not_authenticated(secure_loop):
    rogue = secure_loop["rogue"]
    # Its own (foreign) permissions let it make the writer ...
    assert "WRITER nav/position created" in rogue.output(), rogue.output()
    # ... but no one authenticates it: it reads nothing, and nothing it wrote arrived.
    for kind in ("speed", "direction", "tracking_error", "position"):
        assert not probe_lines(rogue, kind), kind
    assert max(n for _, n, _ in probe_lines(secure_loop["monitor"], "position")) < FALSE_NORTH / 2


def test_monitor_enclave_may_read_but_not_publish_positions(secure_loop):
    out = secure_loop["monitor"].output()
    assert re.search(r"WRITER nav/position refused: .*", out), out
    print(re.search(r"WRITER nav/position refused: .*", out).group(0))


def test_path_status_reaches_the_secure_monitor(secure_loop):
    """The monitor, allowed to read guidance/path_status, gets the status the
    node publishes at start (latched): its Section VI waypoints accepted. A
    DiagnosticStatus ends in a string, so its CDR is not a multiple of 4
    bytes; RustDDS's crypto did not decode such a payload until
    crates/rustdds's padded-encoded-payload patch (docs/SROS2.md)."""
    m = secure_loop["monitor"]
    assert "READER guidance/path_status refused" not in m.output()
    statuses = [line for line in m.lines if line.startswith("path_status ")]
    assert "path_status 0 accepted: 2 waypoints in force" in statuses, m.output()[-3000:]
    # A payload that fails its MAC is logged as a bare SecurityError.
    assert "message_receiver] SecurityError" not in m.output()


@pytest.mark.parametrize("durability", ["volatile", "latched"])
def test_a_planner_path_over_sros2(keystores, durability):
    """A mission planner holding /vessel/planner sends one path, volatile
    (rclpy's default QoS; it matches the node's volatile path reader) or
    latched (both of its path readers, in one participant: keyed by
    crates/rustdds's shared-remote-endpoint-handle patch); the node takes
    it, and the planner reads both statuses: the latched one the node
    started with (waiting for a path) and the path's, with its stamp. A
    monitor started after that gets the latest status, latched (these
    payloads decode since crates/rustdds's padded-encoded-payload patch)."""
    ks, _ = keystores
    guidance = start_secure(guidance_bin(), ks, GUIDANCE_NODE, domain=PATH_DOMAIN)
    planner = start_probe(ks, "--publish-path", durability, domain=PATH_DOMAIN, enclave="/vessel/planner")
    taken = "new path with 3 waypoints"
    accepted = "PATH_STATUS 0 321.500000000 accepted: 3 waypoints in force"
    latest = "path_status 0 accepted: 3 waypoints in force"
    monitor = None
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not any(line.startswith("PATH sent") for line in planner.lines):
            time.sleep(0.2)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and taken not in guidance.output():
            time.sleep(0.2)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and accepted not in planner.lines:
            time.sleep(0.2)
        monitor = start_probe(ks, domain=PATH_DOMAIN)
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and latest not in monitor.lines:
            time.sleep(0.2)
        p_out, g_out, m_out = planner.output(), guidance.output(), monitor.output()
    finally:
        for p in (monitor, planner, guidance):
            if p is not None:
                p.stop()
    sent = [line for line in planner.lines if line.startswith("PATH sent")]
    assert sent and sent[0] == f"PATH sent 321.5 {1 if durability == 'volatile' else 2}", p_out
    assert taken in g_out, g_out[-3000:]
    statuses = [line for line in planner.lines if line.startswith("PATH_STATUS")]
    assert statuses and statuses[0].startswith("PATH_STATUS 1 ?.? waiting for a path"), p_out
    assert accepted in statuses, p_out
    assert "message_receiver] SecurityError" not in p_out
    assert "message_receiver] SecurityError" not in m_out
    # The monitor joined after both statuses were written: it gets the
    # latest last (RustDDS trims a keep-last history on a timer, so the
    # start status may come before it).
    monitor_statuses = [line for line in monitor.lines if line.startswith("path_status ")]
    assert monitor_statuses and monitor_statuses[-1] == latest, m_out[-3000:]


def test_enforce_refuses_a_missing_enclave(keystores):
    ks, _ = keystores
    r = subprocess.run(
        [guidance_bin(), "--ros-args", "--enclave", "/vessel/nobody"],
        env=secure_env(ks), capture_output=True, text=True, timeout=30,
    )
    out = r.stdout + r.stderr
    assert r.returncode != 0, out
    assert "SECURITY ERROR" in out and "/vessel/nobody" in out and "cert.pem" in out, out


def test_keystore_layout_and_permissions_follow_the_policy(keystores):
    ks, _ = keystores
    enclave = ks / "enclaves" / "vessel" / "los_guidance"
    for f in ("identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem",
              "governance.p7s", "permissions.p7s", "permissions.xml"):
        assert (enclave / f).is_file(), f
    subj = subprocess.run(["openssl", "x509", "-in", str(enclave / "cert.pem"), "-noout", "-subject"],
                          capture_output=True, text=True).stdout
    assert "/vessel/los_guidance" in subj, subj
    for doc in (enclave / "permissions.p7s", ks / "enclaves" / "governance.p7s"):
        v = subprocess.run(["openssl", "smime", "-verify", "-in", str(doc), "-CAfile",
                            str(ks / "public" / "permissions_ca.cert.pem"), "-out", os.devnull],
                           capture_output=True, text=True)
        assert v.returncode == 0, v.stderr
    perm = (enclave / "permissions.xml").read_text()
    assert f"<domains><id>{DOMAIN}</id><id>{PATH_DOMAIN}</id></domains>" in perm
    assert "<topic>rt/vessel/guidance/heading_ref</topic>" in perm
    assert "<topic>rq/vessel/los_guidance/set_parametersRequest</topic>" in perm
    monitor = (ks / "enclaves" / "vessel" / "monitor" / "permissions.xml").read_text()
    publish = monitor.split("<publish>")[1].split("</publish>")[0]
    assert "rt/vessel/nav/position" not in publish and "set_parameters" not in monitor
    planner = (ks / "enclaves" / "vessel" / "planner" / "permissions.xml").read_text()
    publish = planner.split("<publish>")[1].split("</publish>")[0]
    assert "<topic>rt/vessel/guidance/path</topic>" in publish and "rt/vessel/nav/" not in publish


def test_policy_grants_what_the_topic_table_lists():
    """msg_config/security/policy.xml against msg_config/topics.yaml: each
    node may use its own topics and services, and nothing more but /clock
    (ros2-client's spinner reads it) and the parameter services."""
    import xml.etree.ElementTree as ET

    import yaml

    table = yaml.safe_load((REPO / "msg_config" / "topics.yaml").read_text())
    policy = ET.parse(REPO / "msg_config" / "security" / "policy.xml").getroot()
    params = {f"~/{s}" for s in ("describe_parameters", "get_parameter_types", "get_parameters",
                                 "list_parameters", "set_parameters", "set_parameters_atomically")}

    def granted(node, kind, mode):
        p = policy.find(f".//profile[@node='{node}']")
        return {e.text for g in p.findall(f"{kind}s[@{mode}='ALLOW']") for e in g.findall(kind)}

    for node, key in (("los_guidance", "guidance_node"), ("vessel_sim", "vessel_sim_node")):
        entry = table[key]
        assert granted(node, "topic", "subscribe") == set(entry["subscribes"]) | {"/clock"}, node
        assert granted(node, "topic", "publish") == set(entry["publishes"]), node
        assert granted(node, "service", "reply") == set(entry.get("services") or {}) | params, node
