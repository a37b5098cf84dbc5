"""guidance_node's parameters from rclpy: list/get/set through the standard
parameter services, a gain change visible in the next references exactly
as eq. (37) predicts, rejected invalid values, and start-up values from
--params-file and -p.

    guidance_node --ros-args --params-file msg_config/guidance_node.yaml
"""

import math

import pytest
import yaml

from node_harness import (
    GUIDANCE_NODE,
    GUIDANCE_PARAMS,
    paper_params_for_any_node,
    SECTION_VI,
    NavFeed,
    Outputs,
    RosSession,
    diag_values,
    param_value,
    start_guidance,
)

DOMAIN = 43
DT_S = 0.05


def file_params():
    doc = yaml.safe_load(GUIDANCE_PARAMS.read_text())
    (key,) = doc
    assert key == "/**/los_guidance"
    return doc[key]["ros__parameters"]


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_param_client")
    yield s
    s.close()


@pytest.fixture(scope="module")
def guidance(session):
    node = start_guidance(DOMAIN, "--params-file", str(GUIDANCE_PARAMS))
    yield node
    node.stop()


def test_file_holds_section_vi():
    got = file_params()
    assert {k: got.get(k) for k in SECTION_VI} == SECTION_VI


def test_list_and_get_with_async_parameter_client(guidance, session):
    from rclpy.parameter_client import AsyncParameterClient

    client = AsyncParameterClient(session.node, GUIDANCE_NODE)
    assert client.wait_for_services(timeout_sec=15.0), "parameter services of /vessel/los_guidance"
    listed = session.spin_future(client.list_parameters(), what="list_parameters").result.names
    expected = file_params()
    missing = sorted(set(expected) - set(listed))
    assert not missing, f"list_parameters lacks {missing}; listed {sorted(listed)}"
    names = sorted(expected)
    values = session.spin_future(client.get_parameters(names), what="get_parameters").values
    got = dict(zip(names, (param_value(v) for v in values)))
    assert got == expected
    # Types as declared: doubles stay doubles, waypoints a double array.
    from rcl_interfaces.msg import ParameterType

    types = dict(zip(names, (v.type for v in values)))
    assert types["waypoints"] == ParameterType.PARAMETER_DOUBLE_ARRAY
    assert types["kx"] == ParameterType.PARAMETER_DOUBLE
    assert types["use_sim_time"] == ParameterType.PARAMETER_BOOL


def file_descriptions():
    """{name: (comment text, (from, to) or None, start-up only)} from the
    comments of the parameter file, generated from the same table as the
    node's descriptors."""
    import re

    out, comment = {}, []
    for line in GUIDANCE_PARAMS.read_text().splitlines():
        text = line.strip()
        if text.startswith("# ---") or not line.startswith("    ") or text.endswith("(empty by default)"):
            # (An empty array stays commented out: rcl cannot type `[]`.)
            comment = []
        elif text.startswith("#"):
            comment.append(text[1:].strip())
        elif ":" in text:
            name = text.split(":", 1)[0]
            joined = " ".join(comment)
            m = re.search(r"range \[([^,\]]+), ([^\]]+)\]", joined)
            rng = (float(m.group(1)), float(m.group(2))) if m else None
            out[name] = (joined, rng, "(start-up only)" in joined)
            comment = []
    return out


def test_describe_parameters_gives_description_unit_range_and_read_only(guidance, session):
    """Every parameter has a description (with unit and equation), its
    type, a floating-point range wherever the file's comment gives one,
    and read_only where a change at run time is not supported."""
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import DescribeParameters

    expected = file_descriptions()
    assert len(expected) == len(file_params()), sorted(set(file_params()) - set(expected))
    names = sorted(expected)  # use_sim_time included
    resp = session.call(DescribeParameters, f"{GUIDANCE_NODE}/describe_parameters",
                        DescribeParameters.Request(names=names))
    got = {d.name: d for d in resp.descriptors}
    assert sorted(got) == sorted(names)
    with_range = 0
    for name, (comment, rng, read_only) in expected.items():
        d = got[name]
        own = d.description.split(" Unit: ")[0].split(" Range [")[0].split(" Read-only")[0]
        assert own and comment.startswith(own), (name, d.description, comment)
        assert "not implemented" not in d.description
        assert d.read_only == read_only, name
        if rng is None:
            assert not d.floating_point_range and not d.integer_range, name
        elif d.type == ParameterType.PARAMETER_INTEGER:
            (r,) = d.integer_range
            assert (r.from_value, r.to_value) == tuple(int(x) for x in rng), name
            with_range += 1
        else:
            (r,) = d.floating_point_range
            assert (r.from_value, r.to_value) == pytest.approx(rng, rel=1e-12), name
            with_range += 1
    assert with_range >= 17
    # Units and equations are in the description.
    assert "eq. (18)" in got["k2"].description and "1/s^2" in got["k2"].description
    assert got["waypoints"].type == ParameterType.PARAMETER_DOUBLE_ARRAY
    assert got["law"].type == ParameterType.PARAMETER_STRING
    assert "adaptive, los, ilos, alos" in got["law"].additional_constraints
    assert got["autostart"].read_only and got["autostart"].type == ParameterType.PARAMETER_BOOL
    assert got["use_sim_time"].type == ParameterType.PARAMETER_BOOL and got["use_sim_time"].description


def test_out_of_range_set_is_rejected_as_rcl_does(guidance, session):
    result = session.set_parameters(GUIDANCE_NODE, {"s_max": 1.2})["s_max"]
    assert not result.successful
    assert "[0.01, 0.999]" in result.reason, result.reason


def eq37(values, kx, ut=5.0, delta=50.0):
    """u_rd of eq. (37) from the diagnostics' state of the last step, vr = 0:
    u_rd = sqrt(1 + xi^2) (Ut + alpha_x - kx xe), xi = tan(atan(e / Delta)),
    e = ye + alpha_y."""
    xe = float(values["xe_m"])
    e = float(values["ye_m"]) + float(values["alpha_y_m"])
    xi = e / delta
    return math.sqrt(1 + xi * xi) * (ut + float(values["alpha_x_m_s"]) - kx * xe), xi, xe


def test_set_gain_changes_next_reference(guidance, session):
    """Vessel held still behind the virtual particle, beside the path, so
    xe < 0 grows each step. kx 0.5 -> 2.0 changes the very next u_rd by
    sqrt(1 + xi^2) * 1.5 * |xe|, exactly eq. (37)."""
    from diagnostic_msgs.msg import DiagnosticArray

    out = Outputs(session)
    feed = NavFeed(session, out)
    diags = []
    sub = session.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    gamma = math.atan2(200.0, 60.0)
    # 3 m to port of the first waypoint, heading along the path, 5 m/s.
    north, east = -3.0 * math.sin(gamma), 3.0 * math.cos(gamma)
    hold = dict(north=north, east=east, psi=gamma, ur=5.0)

    def report_after(steps):
        """The first diagnostics that describe step number `steps`."""
        session.spin_until(
            lambda: diags and diag_values(diags[-1].status[0]).get("steps") == str(steps),
            timeout=5.0,
            what=f"diagnostics reporting {steps} steps",
        )
        return diag_values(diags[-1].status[0])

    try:
        feed.wait_matched()
        steps = 8
        for k in range(steps):
            _, u_rd_before, _, _ = feed.step(k * DT_S, **hold)
        # One step per answered stamp (a re-sent stamp is rejected, not stepped).
        v_before = report_after(steps)
        pred, xi, xe = eq37(v_before, kx=0.5)
        assert float(v_before["u_rd_m_s"]) == pytest.approx(u_rd_before, abs=2e-6)
        assert u_rd_before == pytest.approx(pred, abs=1e-4), "eq. (37) with kx = 0.5"
        assert xe < -1.0, f"xe = {xe}: vessel should be well behind the particle"

        results = session.set_parameters(GUIDANCE_NODE, {"kx": 2.0})
        assert results["kx"].successful, results["kx"].reason
        assert session.get_parameters(GUIDANCE_NODE, ["kx"]) == {"kx": 2.0}

        _, u_rd_after, _, _ = feed.step(steps * DT_S, **hold)
        v_after = report_after(steps + 1)
        pred_new, xi_new, xe_new = eq37(v_after, kx=2.0)
        pred_old_gain, _, _ = eq37(v_after, kx=0.5)
        print(
            f"kx 0.5 -> 2.0: u_rd {u_rd_before:.6f} -> {u_rd_after:.6f} m/s; xe {xe:.4f} -> {xe_new:.4f} m, "
            f"xi {xi_new:.5f}; eq. (37) predicts {pred_new:.6f} (kx = 2.0) vs {pred_old_gain:.6f} (kx = 0.5)"
        )
        assert u_rd_after == pytest.approx(pred_new, abs=1e-4), "eq. (37) with the new kx = 2.0"
        jump = u_rd_after - pred_old_gain
        assert jump == pytest.approx(-1.5 * math.sqrt(1 + xi_new**2) * xe_new, abs=1e-4)
        assert jump > 1.0
    finally:
        session.node.destroy_subscription(sub)
        feed.destroy()
        out.destroy()
        results = session.set_parameters(GUIDANCE_NODE, {"kx": 0.5})
        assert results["kx"].successful


@pytest.mark.parametrize(
    "name, value, reason_has",
    [
        ("k4", -1.0, "[1e-6, 1e6]"),  # outside its range (describe_parameters)
        ("k3", -20.0, "Hurwitz"),  # kx + k3 = -19.5 <= 0
        ("kx", -1.0, "kx"),
        ("lookahead_m", -5.0, "lookahead_m"),
        ("lookahead_m", math.inf, "lookahead_m"),
        ("virtual_speed_m_s", math.nan, "virtual_speed_m_s"),
        ("waypoints", [0.0, 0.0, 0.0, 0.0], "waypoint"),
        ("waypoints", [0.0, 0.0, 60.0], "pairs"),
        ("input_timeout_s", 0.0, "input_timeout_s"),
        ("kx", 2, "type"),  # an integer for a double parameter
    ],
)
def test_invalid_set_rejected_and_old_value_kept(guidance, session, name, value, reason_has):
    old = session.get_parameters(GUIDANCE_NODE, [name])[name]
    result = session.set_parameters(GUIDANCE_NODE, {name: value})[name]
    print(f"set {name} = {value!r}: successful={result.successful} reason={result.reason!r}")
    assert not result.successful, f"{name} = {value!r} was accepted"
    assert reason_has.lower() in result.reason.lower(), result.reason
    assert session.get_parameters(GUIDANCE_NODE, [name]) == {name: old}
    assert old == SECTION_VI[name]


def test_params_file_and_p_override(session):
    """-p on the command line wins over --params-file; the rest comes from the file."""
    # The file's section for any node name: its own is /**/los_guidance.
    node = start_guidance(DOMAIN, "-r", "__node:=los_override", "--params-file", str(paper_params_for_any_node()),
                          "-p", "lookahead_m:=30.0", expect_fqn="/vessel/los_override")
    try:
        got = session.get_parameters("/vessel/los_override", sorted(SECTION_VI))
    finally:
        node.stop()
    assert got == {**SECTION_VI, "lookahead_m": 30.0}


def test_custom_params_file_with_wildcard(session, tmp_path):
    """A `/**:` section applies to any node; a later, node-specific section
    and then -p override it."""
    params = tmp_path / "custom.yaml"
    params.write_text(
        "/**:\n"
        "  ros__parameters:\n"
        "    virtual_speed_m_s: 3.0\n"
        "    k1: 7.0\n"
        "    waypoints: [10.0, 0.0, 10.0, 100.0, 50.0, 150.0]\n"
        "/vessel/los_custom:\n"
        "  ros__parameters:\n"
        "    k1: 8.0\n"
    )
    node = start_guidance(DOMAIN, "-r", "__node:=los_custom", "--params-file", str(params),
                          "-p", "k2:=0.5", expect_fqn="/vessel/los_custom")
    try:
        got = session.get_parameters("/vessel/los_custom", sorted(SECTION_VI))
    finally:
        node.stop()
    assert got == {
        **SECTION_VI,
        "virtual_speed_m_s": 3.0,
        "k1": 8.0,
        "k2": 0.5,
        "waypoints": [10.0, 0.0, 10.0, 100.0, 50.0, 150.0],
    }


def test_path_topic_replaces_waypoints_and_restarts_particle(guidance, session):
    """A nav_msgs/Path on guidance/path becomes the `waypoints` parameter,
    and the next step starts the particle at its first waypoint: the
    errors are the vessel's offset from that waypoint in the new path
    frame."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    new = [(100.0, -50.0), (100.0, 150.0), (300.0, 150.0)]
    flat = [c for p in new for c in p]
    out = Outputs(session)
    feed = NavFeed(session, out)
    pub = session.node.create_publisher(Path, "/vessel/guidance/path", 10)
    msg = Path()
    msg.header.frame_id = "ned"
    for n, e in new:
        pose = PoseStamped()
        pose.header.frame_id = "ned"
        pose.pose.position.x, pose.pose.position.y = n, e
        msg.poses.append(pose)
    try:
        feed.wait_matched()
        session.spin_until(lambda: pub.get_subscription_count() > 0, timeout=10.0, what="guidance/path matched")
        # Steps on the old path first, so that the restart is visible. (Stamps
        # go on from the gain test's; a jump of more than reset_after_s in
        # little wall time would be dropped as a glitch.)
        feed.step(1.0, 0.0, 0.0, 1.0, 5.0)
        feed.step(1.05, 0.2, 0.2, 1.0, 5.0)

        def waypoints_now():
            return session.get_parameters(GUIDANCE_NODE, ["waypoints"])["waypoints"] == flat

        for _ in range(10):
            pub.publish(msg)
            session.spin_for(0.3)
            if waypoints_now():
                break
        assert waypoints_now(), "waypoints parameter did not take the nav_msgs/Path"
        # Vessel 30 m south-east of the new first waypoint; first segment heads East.
        north, east = 100.0 - 10.0, -50.0 + 20.0
        _, _, xe, ye = feed.step(1.1, north, east, math.pi / 2, 5.0)
        print(f"after the Path: xe={xe!r} ye={ye!r} (expected 20, 10)")
        # Path frame of segment 0 (gamma_p = 90 deg): x along East, y toward South.
        assert xe == pytest.approx(20.0, abs=1e-9)
        assert ye == pytest.approx(10.0, abs=1e-9)
    finally:
        session.node.destroy_publisher(pub)
        feed.destroy()
        out.destroy()
        result = session.set_parameters(GUIDANCE_NODE, {"waypoints": SECTION_VI["waypoints"]})["waypoints"]
        assert result.successful, result.reason
