"""rosbag2 / MCAP both ways, checked by tools that are not ours.

a. A closed loop over DDS (vessel_sim_node + guidance_node, the paper's
   parameter files, time_scale 10, use_sim_time), recorded from rclpy with
   raw subscriptions for ~25 simulated seconds and written as a rosbag2
   folder (MCAP storage, zstd chunks) by the independent `rosbags` package,
   as `ros2 bag record` would: `adaptive_los plot BAG --out DIR` reads it,
   says which topics it used and warns about the one it could not, draws
   figures.png, and the final cross-track error and estimate on its page
   are the ones rclpy received.
b. `adaptive_los simulate --mcap FILE` (Section VI) read back by Foxglove's
   `mcap` reader with `mcap-ros2-support`'s decoder, which builds its
   decoders from the schemas in the file: every message decodes, the topics
   and types are the live ones, the schemas are rosbag2's text, the
   channel metadata rosbag2's, and the final estimate is 1.000 m/s toward
   -40 deg.

    guidance_node   --ros-args --params-file msg_config/guidance_node.yaml -p use_sim_time:=true
    vessel_sim_node --ros-args --params-file msg_config/vessel_sim_node.yaml -p time_scale:=10.0
"""

import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import BIN_DIR, REPO
from node_harness import SIM_PARAMS, RosSession, start_guidance, start_sim, stamp_s

DOMAIN = 49
RECORD_SIM_S = 25.0
CRATE_MSG = REPO / "crates" / "adaptive_los_bag" / "msg"

# The live topics (msg_config/topics.yaml) and their types.
TOPICS = {
    "/vessel/nav/position": "geometry_msgs/msg/PointStamped",
    "/vessel/nav/heading": "std_msgs/msg/Float64",
    "/vessel/nav/relative_velocity": "geometry_msgs/msg/TwistStamped",
    "/vessel/guidance/heading_ref": "std_msgs/msg/Float64",
    "/vessel/guidance/surge_ref": "std_msgs/msg/Float64",
    "/vessel/guidance/tracking_error": "geometry_msgs/msg/Vector3Stamped",
    "/vessel/guidance/current/speed": "std_msgs/msg/Float64",
    "/vessel/guidance/current/direction": "std_msgs/msg/Float64",
    "/vessel/guidance/current/velocity": "geometry_msgs/msg/Vector3Stamped",
    "/vessel/sim/current_truth": "geometry_msgs/msg/Vector3Stamped",
}
PATH_TOPIC = ("/vessel/guidance/path", "nav_msgs/msg/Path")
# Recorded too, and not a type the figures use: plot must say so.
UNUSED = ("/vessel/guidance/heading_ref_stamped", "geometry_msgs/msg/QuaternionStamped")
LATCHED = {
    "/vessel/guidance/current/speed",
    "/vessel/guidance/current/direction",
    "/vessel/guidance/current/velocity",
    "/vessel/sim/current_truth",
    "/vessel/guidance/path",
}


def adaptive_los_bin():
    path = BIN_DIR / "adaptive_los"
    if not path.exists():
        pytest.fail(f"{path} not built: run `cargo build --bins` (tests/run_all.sh does)")
    return str(path)


def msg_class(type_name):
    import importlib

    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY if os.environ.get("ROS_DISTRO") == "jazzy" else Stores.ROS2_KILTED)


def png_size(path):
    data = Path(path).read_bytes()[:24]
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", f"{path} is not a PNG"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def svg_number(svg, pattern):
    m = re.search(pattern, svg)
    assert m, f"no {pattern!r} in the figure page's notes"
    return float(m.group(1))


# ------------------------------------------------------------ a. plot --
@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """The closed loop recorded from rclpy (raw CDR, receive time in ns)
    and written by rosbags as a rosbag2 folder with MCAP storage."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import Vector3Stamped

    session = RosSession(DOMAIN, "py_bag_recorder")
    got = []  # (topic, bytes, receive ns)
    qos = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
    subs = [
        session.node.create_subscription(
            msg_class(ty), topic, lambda data, t=topic: got.append((t, data, time.time_ns())), qos, raw=True
        )
        for topic, ty in [*TOPICS.items(), UNUSED]
    ]

    def sim_span():
        """Simulated seconds between the first and the last tracking error."""
        errors = [d for t, d, _ in got if t == "/vessel/guidance/tracking_error"]
        if not errors:
            return -1.0
        first, last = (stamp_s(deserialize_message(d, Vector3Stamped).header) for d in (errors[0], errors[-1]))
        return last - first

    guidance = sim = None
    t0 = time.monotonic()
    try:
        guidance = start_guidance(DOMAIN, "-p", "use_sim_time:=true")
        sim = start_sim(DOMAIN, "--params-file", str(SIM_PARAMS), "-p", "time_scale:=10.0")
        deadline = time.monotonic() + 30.0
        while sim_span() < RECORD_SIM_S:
            session.spin_for(0.25)
            assert time.monotonic() < deadline, f"only {sim_span():.1f} s of tracking_error recorded"
        assert sim.stop() == 0, sim.output()
        sim = None
        session.spin_for(0.5)  # what the guidance node still answers
    finally:
        for node in (sim, guidance):
            if node is not None:
                node.stop()
        for s in subs:
            session.node.destroy_subscription(s)
        session.close()
    wall_s = time.monotonic() - t0

    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

    store = typestore()
    forever = QosTime(9223372036, 854775807)
    bag = tmp_path_factory.mktemp("rosbag2") / "closed_loop"
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    connections = {}
    for topic, ty in [*TOPICS.items(), UNUSED]:
        latched = topic in LATCHED
        offered = Qos(
            QosHistory.KEEP_LAST,
            1 if latched else 10,
            QosReliability.RELIABLE,
            QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
            forever,
            forever,
            QosLiveliness.AUTOMATIC,
            forever,
            False,
        )
        connections[topic] = writer.add_connection(topic, ty, typestore=store, offered_qos_profiles=[offered])
    for topic, data, ns in got:
        writer.write(connections[topic], ns, data)
    writer.close()
    return {"bag": bag, "got": got, "wall_s": wall_s}


def test_plot_reads_a_rosbags_recording_of_the_closed_loop(recording, tmp_path):
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import Vector3Stamped
    from std_msgs.msg import Float64

    got = recording["got"]
    counts = {t: sum(1 for g in got if g[0] == t) for t in [*TOPICS, UNUSED[0]]}
    print(f"recorded {len(got)} messages in {recording['wall_s']:.1f} s wall: {counts}")
    assert recording["wall_s"] < 40.0
    assert all(counts[t] > 0 for t in TOPICS), counts
    errors = [deserialize_message(d, Vector3Stamped) for t, d, _ in got if t == "/vessel/guidance/tracking_error"]
    last = max(errors, key=lambda m: stamp_s(m.header))
    speeds = [deserialize_message(d, Float64).data for t, d, _ in got if t == "/vessel/guidance/current/speed"]

    out = tmp_path / "figures"
    r = subprocess.run(
        [adaptive_los_bin(), "plot", str(recording["bag"]), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "RUST_BACKTRACE": "0"},
    )
    print(r.stdout, r.stderr)
    assert r.returncode == 0, r.stderr
    summary = r.stdout.splitlines()[0]
    assert summary.startswith(f"read {recording['bag']}: {len(TOPICS)} of 11 topics ("), summary
    for topic in TOPICS:
        assert topic in summary, f"{topic} not named in: {summary}"
    assert f", {len(got)} messages, " in summary, summary
    # The one topic it cannot use is named, with why.
    warnings = [l for l in r.stderr.splitlines() if l.startswith("warning: ")]
    assert warnings == [
        f"warning: {UNUSED[0]} ({UNUSED[1]}, {counts[UNUSED[0]]} messages) not used: not a type the figures use"
    ], r.stderr
    assert png_size(out / "figures.png") == (1800, 2160)

    # The page's numbers are what rclpy received: the last tracking error
    # (its stamp ends the time axis) and the estimate of that step.
    svg = (out / "figures.svg").read_text()
    t_end = svg_number(svg, r"stamps t = [-0-9.]+ to ([-0-9.]+) s")
    xe = svg_number(svg, r"xe = ([-0-9.e+]+) m")
    ye = svg_number(svg, r"ye = ([-0-9.e+]+) m")
    uc = svg_number(svg, r"Uc est\. = ([-0-9.]+) m/s")
    print(f"page: t_end {t_end} xe {xe} ye {ye} Uc_hat {uc}; rclpy: {stamp_s(last.header)} {last.vector.x} {last.vector.y} {speeds[-1]}")
    assert t_end == pytest.approx(stamp_s(last.header), abs=0.051)
    # Three significant digits on the page.
    assert abs(ye) == pytest.approx(abs(last.vector.y), rel=6e-3, abs=1e-12)
    assert ye == pytest.approx(last.vector.y, rel=6e-3, abs=1e-12)
    assert xe == pytest.approx(last.vector.x, rel=6e-3, abs=1e-12)
    assert uc == pytest.approx(speeds[-1], abs=6e-5)
    assert "not in the recording" in svg


# ---------------------------------------------------------- b. --mcap --
def rosbag2_full_text(type_name, share):
    """rosbag2_cpp's LocalMessageDefinitionSource::get_full_text, after its
    source: the .msg file, then each field type its regex finds (sorted,
    depth first, once) behind 80 '=' and 'MSG: <name>'."""
    field_type = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
    primitives = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
                  "int32", "uint32", "int64", "uint64", "string"}  # fmt: skip
    seen = set()

    def text_of(name):
        parts = name.split("/")
        return (share / parts[0] / "msg" / f"{parts[-1]}.msg").read_bytes().decode()

    def append(name):
        text = text_of(name)
        package = name.split("/")[0]
        deps = set()
        for m in field_type.finditer(text):
            t = m.group(1)
            if t not in primitives:
                deps.add(t if "/" in t else f"{package}/{t}")
        out = text
        for dep in sorted(deps):
            if dep not in seen:
                seen.add(dep)
                out += "\n" + "=" * 80 + "\nMSG: " + dep + "\n" + append(dep)
        return out

    return append(type_name)


def without_comments(text):
    return [l.split("#")[0].rstrip() for l in text.splitlines() if l.split("#")[0].strip()]


@pytest.fixture(scope="module")
def simulated_mcap(tmp_path_factory):
    d = tmp_path_factory.mktemp("simulate")
    mcap_path = d / "section_vi.mcap"
    r = subprocess.run(
        [adaptive_los_bin(), "simulate", "--out", str(d / "out"), "--mcap", str(mcap_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert f"wrote {mcap_path} (250011 messages on 11 topics, 250.0 s;" in r.stdout, r.stdout
    return mcap_path


def test_simulate_mcap_decodes_with_foxglove_mcap_ros2(simulated_mcap):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from ruamel.yaml import YAML

    expected = {**TOPICS, PATH_TOPIC[0]: PATH_TOPIC[1]}
    counts, last, frames = {}, {}, {}
    with open(simulated_mcap, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        total = summary.statistics.message_count
        channels = {c.topic: c for c in summary.channels.values()}
        assert {t: summary.schemas[c.schema_id].name for t, c in channels.items()} == expected
        store = typestore()
        for topic, c in channels.items():
            schema = summary.schemas[c.schema_id]
            assert c.message_encoding == "cdr" and schema.encoding == "ros2msg", topic
            text = schema.data.decode()
            # rosbag2's concatenation, by its own rule, of the .msg files the
            # crate carries; those are the installed ones (Kilted's text;
            # Jazzy's differ in comments only).
            assert text == rosbag2_full_text(schema.name, CRATE_MSG), topic
            assert c.metadata["topic_type_hash"] == store.hash_rihs01(schema.name), topic
            qos = YAML(typ="safe").load(c.metadata["offered_qos_profiles"])
            latched = topic in LATCHED
            assert len(qos) == 1 and qos[0]["reliability"] == "reliable", qos
            assert qos[0]["durability"] == ("transient_local" if latched else "volatile"), (topic, qos)
            assert qos[0]["depth"] == (1 if latched else 10)
        for schema, channel, message, msg in reader.iter_decoded_messages():
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            last[topic] = msg
            if hasattr(msg, "header"):
                frames.setdefault(topic, set()).add(msg.header.frame_id)
                stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                assert stamp_ns == message.log_time, f"{topic}: stamp {stamp_ns} != log time {message.log_time}"
            if topic == PATH_TOPIC[0]:
                assert message.log_time == 0
                assert [(p.pose.position.x, p.pose.position.y) for p in msg.poses] == [(0.0, 0.0), (60.0, 200.0)]
    assert sum(counts.values()) == total == 250011, counts
    assert counts == {t: (1 if t == PATH_TOPIC[0] else 25001) for t in expected}, counts
    # The live nodes' frames: position and outputs ned, twist base_link_frd.
    assert frames.pop("/vessel/nav/relative_velocity") == {"base_link_frd"}
    assert all(f == {"ned"} for f in frames.values()), frames

    speed = last["/vessel/guidance/current/speed"].data
    direction = math.degrees(last["/vessel/guidance/current/direction"].data)
    v = last["/vessel/guidance/current/velocity"].vector
    truth = last["/vessel/sim/current_truth"].vector
    te = last["/vessel/guidance/tracking_error"].vector
    print(f"final: Uc_hat {speed:.6f} m/s toward {direction:.5f} deg; xe {te.x:.2e} ye {te.y:.2e}")
    assert speed == pytest.approx(1.0, abs=1e-3)
    assert direction == pytest.approx(-40.0, abs=1e-3)
    assert math.hypot(v.x, v.y) == pytest.approx(speed, abs=1e-12)
    assert (truth.x, truth.y) == pytest.approx((math.cos(math.radians(-40)), math.sin(math.radians(-40))), abs=1e-12)
    assert abs(te.x) < 1e-2 and abs(te.y) < 1e-2


def test_the_crates_msg_files_are_the_installed_ones():
    """What the schemas are built from is what this distro installs (Kilted
    byte for byte; Jazzy's builtin_interfaces/Time has longer comments)."""
    share = Path(sys.prefix) / "share"
    files = sorted(CRATE_MSG.glob("*/msg/*.msg"))
    assert len(files) == 13
    for f in files:
        installed = share / f.relative_to(CRATE_MSG)
        assert installed.exists(), installed
        if os.environ.get("ROS_DISTRO", "kilted") == "kilted":
            assert f.read_bytes() == installed.read_bytes(), f
        else:
            assert without_comments(f.read_text()) == without_comments(installed.read_text()), f
