"""Sim + guidance over Zenoh (`RMW_IMPLEMENTATION=rmw_zenoh_cpp`, the
`zenoh` feature) through a Zenoh router, watched by an independent Zenoh
client (`eclipse-zenoh`, tests/python/zenoh_harness.py): the Section VI
closed loop converges as over DDS; the topics are under rmw_zenoh's key
expressions with CDR payloads; the nodes' liveliness tokens are there; the
parameter and lifecycle services answer.

Needs `eclipse-zenoh` (the Kilted venv has it) and binaries built with
`--features zenoh` (tests/run_all.sh builds them so).
"""

import math
import time

import pytest
import yaml

zenoh = pytest.importorskip("zenoh", reason="eclipse-zenoh is in the Kilted venv only")

from conftest import REPO, RustNode  # noqa: E402
from node_harness import (  # noqa: E402
    GUIDANCE_PARAMS,
    CURRENT_DIRECTION_DEG,
    CURRENT_SPEED,
    GUIDANCE_NODE,
    UP_PATTERN,
    guidance_bin,
    sim_bin,
    wrap_deg,
)
from zenoh_harness import (  # noqa: E402
    CdrReader,
    CdrWriter,
    Taps,
    call,
    data_key,
    float64,
    liveliness_keys,
    open_client,
    parse_attachment,
    start_router,
    type_hash,
    vector3_stamped,
    wait_for_port,
    zenoh_env,
)

DOMAIN = 71
PORT = 17471
T_END_S = 250.0
WINDOW_S = 20.0
PLACEHOLDER_HASH = "RIHS01_" + "0" * 64
G = "/vessel/guidance"
TOPICS = [f"{G}/heading_ref", f"{G}/surge_ref", f"{G}/current/speed", f"{G}/current/direction",
          f"{G}/current/velocity", f"{G}/tracking_error", "/vessel/sim/current_truth", "/vessel/nav/position"]


def outputs():
    """Every topic both nodes publish (msg_config/topics.yaml), resolved in
    the namespace /vessel, with its ROS type."""
    doc = yaml.safe_load((REPO / "msg_config" / "topics.yaml").read_text())
    out = {}
    for node, name in (("guidance_node", "los_guidance"), ("vessel_sim_node", "vessel_sim")):
        for topic, t in doc[node]["publishes"].items():
            if topic.startswith("~/"):
                topic = f"/vessel/{name}/{topic[2:]}"
            elif not topic.startswith("/"):
                topic = f"/vessel/{topic}"
            out[topic] = t["type"]
    return out


def start_node(binary, *ros_args):
    node = RustNode([binary, "--ros-args", *ros_args], env=zenoh_env(DOMAIN, PORT), ready_pattern=UP_PATTERN)
    assert "no Zenoh backend" not in node.output(), "binaries built without --features zenoh"
    return node


@pytest.fixture(scope="module")
def router():
    r = start_router(PORT)
    wait_for_port(PORT)
    yield r
    r.stop()


@pytest.fixture(scope="module")
def client(router):
    s = open_client(PORT)
    yield s
    s.close()


@pytest.fixture(scope="module")
def closed_loop(client):
    """Section VI to T_END_S of sim time at time_scale 10; the guidance node
    stays up afterwards for the service tests."""
    taps = Taps(client, DOMAIN, TOPICS)
    # What a C++ rmw_zenoh subscriber hears: exact keys, the wheels' hashes.
    exact = Taps(client, DOMAIN, outputs())
    guidance = start_node(guidance_bin(), "--params-file", str(GUIDANCE_PARAMS), "-p", "use_sim_time:=true")
    sim = None
    try:
        sim = start_node(sim_bin(), "-p", "time_scale:=10.0", "-p", "publish_odometry:=true")
        t0 = time.monotonic()

        def sim_time():
            last = taps.latest(f"{G}/tracking_error")
            return vector3_stamped(last[2])[0] if last else 0.0

        taps.wait(lambda: sim_time() >= T_END_S, 150.0, f"sim time reaching {T_END_S} s over Zenoh")
        wall_s = time.monotonic() - t0
        tokens = liveliness_keys(client, DOMAIN)
        assert sim.stop() == 0, sim.output()
        sim_out = sim.output()
        sim = None
        time.sleep(0.5)
        yield {"taps": taps, "exact": exact, "tokens": tokens, "wall_s": wall_s, "guidance": guidance,
               "sim_output": sim_out}
    finally:
        if sim is not None:
            sim.stop()
        taps.close()
        exact.close()
        print(guidance.output()[-3000:])
        guidance.stop()


def test_closed_loop_converges_over_zenoh(closed_loop):
    taps = closed_loop["taps"]
    errors = [vector3_stamped(p) for _, _, p, _ in taps.samples[f"{G}/tracking_error"]]
    velocity = [vector3_stamped(p) for _, _, p, _ in taps.samples[f"{G}/current/velocity"]]
    speed = float64(taps.latest(f"{G}/current/speed")[2])
    direction_deg = math.degrees(float64(taps.latest(f"{G}/current/direction")[2]))
    t_end, _, (xe, ye, _) = errors[-1]
    print(
        f"Zenoh closed loop: t={t_end:.2f} s sim in {closed_loop['wall_s']:.1f} s wall; "
        f"Uc_hat={speed:.6f} m/s beta_c_hat={direction_deg:.4f} deg xe={xe:.3e} ye={ye:.3e} m; "
        f"{len(errors)} tracking_error samples"
    )
    # The sim's truth (published once at start, latched on DDS).
    truth = taps.samples["/vessel/sim/current_truth"]
    assert truth, "no /vessel/sim/current_truth over Zenoh"
    _, _, (tx, ty, _) = vector3_stamped(truth[-1][2])
    assert math.hypot(tx, ty) == pytest.approx(CURRENT_SPEED, abs=1e-9)
    assert math.degrees(math.atan2(ty, tx)) == pytest.approx(CURRENT_DIRECTION_DEG, abs=1e-9)
    # The same bounds as over DDS (test_nodes_closed_loop.py).
    assert abs(speed - CURRENT_SPEED) < 0.02, f"Uc_hat = {speed}"
    assert abs(wrap_deg(direction_deg - CURRENT_DIRECTION_DEG)) < 1.0
    assert abs(xe) < 0.1 and abs(ye) < 0.1
    window = [(t, v) for t, _, v in velocity if t >= t_end - WINDOW_S]
    assert len(window) > 0.5 * WINDOW_S * 20
    worst_speed = max(abs(math.hypot(x, y) - CURRENT_SPEED) for _, (x, y, _) in window)
    worst_dir = max(abs(wrap_deg(math.degrees(math.atan2(y, x)) - CURRENT_DIRECTION_DEG)) for _, (x, y, _) in window)
    worst_ye = max(abs(v[1]) for t, _, v in errors if t >= t_end - WINDOW_S)
    print(f"last {WINDOW_S} s: max |Uc_hat-1|={worst_speed:.2e} max |beta_c_hat+40|={worst_dir:.2e} deg max |ye|={worst_ye:.2e}")
    assert worst_speed < 0.02 and worst_dir < 1.0 and worst_ye < 0.1
    # 20 Hz sim stamps, increasing, hardly a step lost (Zenoh is reliable here).
    stamps = [t for t, _, _ in errors]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    assert min(round(b - a, 6) for a, b in zip(stamps, stamps[1:])) == pytest.approx(0.05, abs=1e-6)
    assert len(stamps) >= 0.95 * (T_END_S / 0.05), f"{len(stamps)} steps answered"


def test_heading_ref_is_under_rmw_zenohs_key_with_a_cdr_payload(closed_loop):
    """A C++ rmw_zenoh node subscribes to the key with the type's REP-2016
    hash; heading_ref carries exactly the hash the Kilted wheels install."""
    taps = closed_loop["taps"]
    samples = taps.samples[f"{G}/heading_ref"]
    assert len(samples) >= 0.95 * (T_END_S / 0.05)
    _, key, payload, att = samples[-1]
    assert key == data_key(DOMAIN, f"{G}/heading_ref", "std_msgs", "msg", "Float64"), key
    assert len(payload) == 12 and payload[:4] == b"\x00\x01\x00\x00", payload
    psi_d = float64(payload)
    assert -math.pi <= psi_d <= math.pi
    # Near the path's course once converged: chi_p = atan2(200, 60), crab angle for the current.
    assert abs(math.degrees(psi_d - math.atan2(200.0, 60.0))) < 20.0, math.degrees(psi_d)
    seqs = [parse_attachment(a)[0] for _, _, _, a in samples[-20:]]
    assert seqs == list(range(seqs[0], seqs[0] + 20)), seqs
    gids = {parse_attachment(a)[2] for _, _, _, a in samples}
    assert len(gids) == 1, "one writer"
    # surge_ref and the current estimate (Float64) have the real hash too.
    for t in ("surge_ref", "current/speed", "current/direction"):
        key = taps.latest(f"{G}/{t}")[1]
        assert key == data_key(DOMAIN, f"{G}/{t}", "std_msgs", "msg", "Float64"), key


def test_every_liveliness_token_carries_the_wheels_type_hash(closed_loop):
    """Every publisher, subscription and service of both nodes announces
    the REP-2016 hash of its type as the wheels install it (computed from
    the type's description, crates/adaptive_los_ros/src/type_description.rs),
    none the all-zero placeholder ros2-client 0.12.1 gave any type outside
    its table (a C++ rmw_zenoh peer never matches that)."""
    checked, wrong = {}, []
    for k in closed_loop["tokens"]:
        p = k.split("/")
        if p[5] not in ("MP", "MS", "SS", "SC") or p[8] not in ("los_guidance", "vessel_sim"):
            continue
        pkg, kind, _, name = p[10].split("::")
        entity = (p[8], p[5], p[9].replace("%", "/"))
        checked[entity] = p[11]
        if p[11] != type_hash(pkg, kind, name.rstrip("_")):
            wrong.append((entity, p[10], p[11]))
    print(f"{len(checked)} entities, e.g. {G}/tracking_error: "
          f"{checked[('los_guidance', 'MP', f'{G}/tracking_error')]}")
    assert not wrong, wrong
    assert PLACEHOLDER_HASH not in checked.values()
    node = GUIDANCE_NODE
    for entity in (("los_guidance", "MP", f"{G}/tracking_error"), ("los_guidance", "MP", f"{G}/path_status"),
                   ("los_guidance", "MS", "/vessel/nav/position"), ("los_guidance", "MS", "/clock"),
                   ("los_guidance", "SS", f"{node}/get_state"), ("los_guidance", "SS", f"{node}/get_parameters"),
                   ("vessel_sim", "MP", "/vessel/nav/odometry"), ("vessel_sim", "MP", "/clock"),
                   ("vessel_sim", "MS", f"{G}/heading_ref")):
        assert entity in checked, entity


def test_an_exact_key_subscriber_hears_every_output_of_both_nodes(closed_loop, client):
    """A subscriber on the exact key (type and wheels' hash) of each topic
    both nodes publish, declared before they start, as rmw_zenoh_cpp
    declares one: every topic arrives, with the key the reader asked for.
    /parameter_events comes with a parameter set here."""
    exact = closed_loop["exact"]
    w = CdrWriter()
    w.u32(1)
    w.string("k1")
    w.u8(3)  # a double
    w.u8(0)
    w.u64(0)
    w.f64(10.0)  # k1 as GUIDANCE_PARAMS sets it
    w.string("")
    for _ in range(5):
        w.u32(0)
    [(_, payload, _)] = call(client, _srv_key("set_parameters", "SetParameters"), w.finish(), seq=7)
    exact.wait(lambda: exact.samples["/parameter_events"], 5.0, "/parameter_events on its exact key")
    counts = {t: len(v) for t, v in exact.samples.items()}
    print("samples per topic on exact keys:", counts)
    assert all(counts.values()), [t for t, n in counts.items() if n == 0]
    for topic, samples in exact.samples.items():
        pkg, kind, name = outputs()[topic].split("/")
        assert samples[-1][1] == data_key(DOMAIN, topic, pkg, kind, name), (topic, samples[-1][1])
    # The steady outputs at 20 Hz (sim time, 250 s), the rest as they come.
    for t in ("heading_ref_stamped", "surge_ref_stamped", "tracking_error", "current/velocity"):
        assert counts[f"{G}/{t}"] >= 0.95 * (T_END_S / 0.05), (t, counts[f"{G}/{t}"])


def test_liveliness_tokens_announce_the_node_and_its_entities(closed_loop, client):
    keys = liveliness_keys(client, DOMAIN)
    nodes = [k for k in keys if k.split("/")[5] == "NN"]
    assert any(k.endswith("/%/%vessel/los_guidance") for k in nodes), nodes
    pubs = [k.split("/") for k in keys if k.split("/")[5] == "MP"]
    heading = [p for p in pubs if p[9] == "%vessel%guidance%heading_ref"]
    assert heading, [p[9] for p in pubs]
    assert heading[0][8] == "los_guidance" and heading[0][10] == "std_msgs::msg::dds_::Float64_"
    assert heading[0][11] == type_hash("std_msgs", "msg", "Float64")
    services = {k.split("/")[9] for k in keys if k.split("/")[5] == "SS"}
    for s in ("get_parameters", "set_parameters", "list_parameters", "get_state", "change_state"):
        assert f"%vessel%los_guidance%{s}" in services, sorted(services)


def _srv_key(name, srv, hash_=None):
    pkg = "lifecycle_msgs" if srv in ("GetState", "ChangeState", "GetAvailableStates") else "rcl_interfaces"
    return data_key(DOMAIN, f"{GUIDANCE_NODE}/{name}", pkg, "srv", srv, hash_ or type_hash(pkg, "srv", srv))


def test_parameter_services_answer_over_zenoh(closed_loop, client):
    w = CdrWriter()
    w.strings([])
    w.u64(0)
    [(_, payload, att)] = call(client, _srv_key("list_parameters", "ListParameters"), w.finish())
    r = CdrReader(payload)
    names = r.seq(r.string)
    assert {"lookahead_m", "k1", "waypoints", "use_sim_time"} <= set(names), names
    assert parse_attachment(att)[0] == 1, "the reply echoes the request's sequence number"

    def get(name):
        w = CdrWriter()
        w.strings([name])
        [(_, payload, _)] = call(client, _srv_key("get_parameters", "GetParameters"), w.finish(), seq=2)
        r = CdrReader(payload)
        return r.seq(r.parameter_value)

    assert get("lookahead_m") == [(3, 50.0)]
    assert get("waypoints") == [(8, [0.0, 0.0, 60.0, 200.0])]
    # set_parameters: lookahead_m to 60 m (a double: type 3).
    w = CdrWriter()
    w.u32(1)
    w.string("lookahead_m")
    w.u8(3)
    w.u8(0)
    w.u64(0)
    w.f64(60.0)
    w.string("")
    for _ in range(5):
        w.u32(0)
    [(_, payload, _)] = call(client, _srv_key("set_parameters", "SetParameters"), w.finish(), seq=3)
    r = CdrReader(payload)
    results = r.seq(lambda: (r.u8() != 0, r.string()))
    assert results == [(True, "")], results
    assert get("lookahead_m") == [(3, 60.0)]


def _empty_request():
    """An empty IDL struct has one uint8 member."""
    w = CdrWriter()
    w.u8(0)
    return w.finish()


def test_lifecycle_services_answer_on_the_wheels_hash(closed_loop, client):
    """get_state and get_available_states answer a client that asks with
    the real hash, as rmw_zenoh's client does."""
    [(_, payload, _)] = call(client, _srv_key("get_state", "GetState"), _empty_request())
    r = CdrReader(payload)
    assert (r.u8(), r.string()) == (3, "active")
    [(_, payload, _)] = call(client, _srv_key("get_available_states", "GetAvailableStates"), _empty_request(),
                             seq=2)
    r = CdrReader(payload)
    states = r.seq(lambda: (r.u8(), r.string()))
    assert (3, "active") in states and (1, "unconfigured") in states and len(states) == 11, states



def test_a_late_joiner_gets_the_latched_outputs(closed_loop, client):
    """A monitor that joins after the loop has ended (the sim stopped, so
    nothing is published any more) and subscribes as rmw_zenoh_cpp does
    for transient local (an advanced subscriber on the exact key, history
    from late publishers): it gets the last path_status, the current
    estimate and its status, as a late DDS reader gets them from a
    transient-local writer. A plain subscriber gets nothing."""
    import zenoh.ext

    latched = {t: v for t, v in outputs().items()
               if t.startswith(f"{G}/current/") or t == f"{G}/path_status"}
    got = {t: [] for t in latched}
    subs = [
        zenoh.ext.declare_advanced_subscriber(
            client, data_key(DOMAIN, t, *ty.split("/")),
            lambda s, t=t: got[t].append(s.payload.to_bytes()),
            history=zenoh.ext.HistoryConfig(detect_late_publishers=True),
            subscriber_detection=True,
        )
        for t, ty in latched.items()
    ]
    plain = []
    plain_sub = client.declare_subscriber(data_key(DOMAIN, f"{G}/current/speed", "std_msgs", "msg", "Float64"),
                                          lambda s: plain.append(s))
    try:
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not all(got.values()):
            time.sleep(0.05)
    finally:
        for s in subs:
            s.undeclare()
        plain_sub.undeclare()
    print("late joiner:", {t: len(v) for t, v in got.items()})
    assert all(got.values()), [t for t, v in got.items() if not v]
    assert all(len(v) == 1 for v in got.values()), {t: len(v) for t, v in got.items()}
    taps = closed_loop["taps"]
    assert got[f"{G}/current/speed"][0] == taps.latest(f"{G}/current/speed")[2]
    assert float64(got[f"{G}/current/speed"][0]) == pytest.approx(CURRENT_SPEED, abs=0.02)
    r = CdrReader(got[f"{G}/path_status"][0])
    level, name, message = r.u8(), r.string(), r.string()
    # Section VI's waypoints come from the params file: accepted at start.
    assert (level, name) == (0, f"{GUIDANCE_NODE}: path") and message.startswith("accepted: "), (level, name, message)
    assert plain == [], "a volatile subscriber gets no history"


def test_two_pairs_in_two_containers_over_zenoh(client, tmp_path):
    """vessel_sim_node --fleet and guidance_node --fleet on Zenoh (one
    session each): every pair learns its own current, heard by the exact
    keys of a C++ subscriber; the same physics as test_fleet.py on DDS."""
    from node_harness import SIM_PARAMS

    pairs = {"boat1": (1.0, -40.0), "boat2": (0.6, 120.0)}
    domain = DOMAIN + 1
    sim_params = tmp_path / "fleet_sim.yaml"
    sim_params.write_text(SIM_PARAMS.read_text() + "".join(
        f"\n/{b}/vessel_sim:\n  ros__parameters:\n    current_speed_m_s: {s}\n    current_direction_deg: {d}\n"
        for b, (s, d) in pairs.items()))
    topics = {f"/{b}/guidance/{t}": ty for b in pairs for t, ty in (
        ("current/speed", "std_msgs/msg/Float64"), ("current/direction", "std_msgs/msg/Float64"),
        ("tracking_error", "geometry_msgs/msg/Vector3Stamped"))}
    taps = Taps(client, domain, topics)

    def start(binary, *ros_args):
        node = RustNode([binary, "--fleet", ",".join(pairs), "--ros-args", *ros_args],
                        env=zenoh_env(domain, PORT), ready_pattern=UP_PATTERN)
        assert "no Zenoh backend" not in node.output(), "binaries built without --features zenoh"
        return node

    # One /clock per pair: `clock` under each member's namespace.
    guidance = start(guidance_bin(), "--params-file", str(GUIDANCE_PARAMS), "-p", "use_sim_time:=true",
                     "-r", "/clock:=clock")
    sim = None
    try:
        sim = start(sim_bin(), "--params-file", str(sim_params), "-p", "time_scale:=10.0", "-r", "/clock:=clock")

        def sim_time(b):
            last = taps.latest(f"/{b}/guidance/tracking_error")
            return vector3_stamped(last[2])[0] if last else 0.0

        taps.wait(lambda: all(sim_time(b) >= T_END_S for b in pairs), 150.0,
                  f"both pairs reaching {T_END_S} s over Zenoh")
        for b, (speed, direction) in pairs.items():
            got_speed = float64(taps.latest(f"/{b}/guidance/current/speed")[2])
            got_dir = math.degrees(float64(taps.latest(f"/{b}/guidance/current/direction")[2]))
            _, _, (xe, ye, _) = vector3_stamped(taps.latest(f"/{b}/guidance/tracking_error")[2])
            print(f"{b} over Zenoh: Uc_hat={got_speed:.4f} m/s beta_c_hat={got_dir:.3f} deg; truth {speed} at {direction}")
            assert abs(got_speed - speed) < 0.02, (b, got_speed)
            assert abs(wrap_deg(got_dir - direction)) < 1.0, (b, got_dir)
            assert abs(ye) < 0.1, (b, ye)
        assert "panicked" not in guidance.output() + sim.output()
    finally:
        taps.close()
        if sim is not None:
            assert sim.stop() == 0, sim.output()
        assert guidance.stop() == 0, guidance.output()
