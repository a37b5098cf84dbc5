"""REP-2016 type hashes: the ones the nodes compute from their type
descriptions (crates/adaptive_los_ros/src/type_description.rs, printed by
examples/type_hashes.rs) against the ones this distro's ROS wheels install
(share/<pkg>/msg|srv/<Type>.json), for every message type of both nodes'
topics (msg_config/topics.yaml), the lifecycle and parameter services and
/rosout. rmw_zenoh keys every entity by this hash, and a C++ peer matches
only the exact one. On DDS the nodes announce it as rmw_fastrtps does
(USER_DATA `typehash=...;`), and rclpy's endpoint info shows it.
"""

import copy
import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import BIN_DIR, REPO, RustNode, spin_until
from node_harness import UP_PATTERN, guidance_bin

SHARE = Path(sys.prefix) / "share"
SERVICES = [
    *(f"rcl_interfaces/srv/{s}" for s in (
        "GetParameters", "SetParameters", "SetParametersAtomically", "ListParameters",
        "DescribeParameters", "GetParameterTypes")),
    *(f"lifecycle_msgs/srv/{s}" for s in (
        "ChangeState", "GetState", "GetAvailableStates", "GetAvailableTransitions")),
]
# Published by every node besides its topics table: /rosout,
# /parameter_events and the lifecycle's transition events.
ALWAYS = ["rcl_interfaces/msg/Log", "rcl_interfaces/msg/ParameterEvent", "lifecycle_msgs/msg/TransitionEvent"]


@pytest.fixture(scope="module")
def ours():
    out = subprocess.run([BIN_DIR / "examples" / "type_hashes"], capture_output=True, text=True,
                         check=True, timeout=30).stdout
    lines = [json.loads(line) for line in out.splitlines()]
    return {o["type"]: o for o in lines}


def wheel(type_name):
    """(hash, description JSON as rosidl hashes it) the wheels install."""
    pkg, kind, name = type_name.split("/")
    data = json.loads((SHARE / pkg / kind / f"{name}.json").read_text())
    [h] = [h["hash_string"] for h in data["type_hashes"] if h["type_name"] == type_name]
    # rosidl_generator_type_description's calculate_type_hash: no default
    # values, separators (", ", ": ").
    d = copy.deepcopy(data["type_description_msg"])
    for t in (d["type_description"], *d["referenced_type_descriptions"]):
        for f in t["fields"]:
            del f["default_value"]
    hashed = json.dumps(d, separators=(", ", ": "))
    assert "RIHS01_" + hashlib.sha256(hashed.encode()).hexdigest() == h, "the hash algorithm as rosidl's"
    return h, hashed


def topic_types():
    doc = yaml.safe_load((REPO / "msg_config" / "topics.yaml").read_text())
    types = set()
    for node in ("guidance_node", "vessel_sim_node"):
        for direction in ("subscribes", "publishes"):
            types |= {t["type"] for t in doc[node][direction].values()}
    types |= {f"lifecycle_msgs/srv/{s}" for s in doc["guidance_node"]["services"].values()}
    return types


def test_every_type_the_nodes_use_is_described(ours):
    used = topic_types() | set(SERVICES) | set(ALWAYS)
    assert len(used) > 20, sorted(used)
    assert used <= set(ours), sorted(used - set(ours))


def test_every_hash_is_the_one_the_wheels_install(ours):
    assert len(ours) == 40, sorted(ours)
    wrong = []
    for type_name, o in sorted(ours.items()):
        h, hashed = wheel(type_name)
        if o["hash"] != h:
            wrong.append(f"{type_name}: ours {o['hash']}, wheels {h}\n  ours   {o['hashed']}\n  wheels {hashed}")
        else:
            assert o["hashed"] == hashed, type_name
    assert not wrong, "\n".join(wrong)
    print(f"{len(ours)} types, e.g. nav_msgs/msg/Odometry {ours['nav_msgs/msg/Odometry']['hash']}")


def test_dds_endpoints_announce_their_type_hash_to_rclpy(rclpy_node):
    """rclpy (Fast DDS) reads the hash from each endpoint's USER_DATA, as
    rmw_fastrtps writes it: `ros2 topic info --verbose` prints it."""
    node = RustNode([guidance_bin(), "--ros-args", "-p", "use_sim_time:=false"], ready_pattern=UP_PATTERN)
    try:
        want = {
            "/vessel/guidance/heading_ref": ("pub", "std_msgs/msg/Float64"),
            "/vessel/guidance/path_status": ("pub", "diagnostic_msgs/msg/DiagnosticStatus"),
            "/vessel/guidance/tracking_error": ("pub", "geometry_msgs/msg/Vector3Stamped"),
            "/rosout": ("pub", "rcl_interfaces/msg/Log"),
            "/vessel/nav/position": ("sub", "geometry_msgs/msg/PointStamped"),
            "/vessel/nav/relative_velocity": ("sub", "geometry_msgs/msg/TwistStamped"),
        }

        def ours(topic, kind):
            get = rclpy_node.get_publishers_info_by_topic if kind == "pub" \
                else rclpy_node.get_subscriptions_info_by_topic
            return [i for i in get(topic) if i.node_name == "los_guidance"]

        spin_until(rclpy_node, lambda: all(ours(t, k) for t, (k, _) in want.items()), timeout=15.0)
        for topic, (kind, ros_type) in want.items():
            [info] = ours(topic, kind)
            assert info.topic_type == ros_type, (topic, info.topic_type)
            assert str(info.topic_type_hash) == wheel(ros_type)[0], (topic, str(info.topic_type_hash))
        print("heading_ref:", str(ours("/vessel/guidance/heading_ref", "pub")[0].topic_type_hash))
    finally:
        node.stop()
