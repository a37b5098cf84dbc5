"""What a guidance node keeps of a busy domain, and where it listens
(issue 13, defects 7 and 14; both fixed in the patched RustDDS of
crates/rustdds, PATCHES.md):

- participants that join and leave (rclpy scripts inspecting the estimates,
  a `ros2 topic echo` run now and then) must not grow the node's memory
  without bound: after a warm-up of 300, 700 more may add less than 2 MB;
- with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST every DDS socket is bound to
  loopback (unicast 127.0.0.1, multicast the group address joined on lo),
  not 0.0.0.0, so nothing sent to another interface reaches the node.
"""

import os
import socket
import struct
import time

import pytest

from conftest import RustNode
from node_harness import UP_PATTERN, RosSession, guidance_bin, node_env, start_guidance

DOMAIN = 62

WARM_UP = 300
CHURN = 700
MAX_GROWTH_KB = 2048


def vm_rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError(f"no VmRSS for {pid}")


def churn(domain, count, first):
    """`count` participants, one after the other: each creates a node and a
    publisher on an input of the guidance node (so both sides match
    endpoints), stays 0.15 s, and leaves cleanly."""
    import rclpy
    from std_msgs.msg import Float64

    for k in range(first, first + count):
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=domain)
        node = rclpy.create_node(f"churn_{k}", context=context)
        node.create_publisher(Float64, "/vessel/nav/heading", 10)
        time.sleep(0.15)
        node.destroy_node()
        rclpy.shutdown(context=context)


@pytest.mark.skipif(
    os.environ.get("ROS_DISTRO") == "kilted",
    reason="3 minutes of churn; once per run is enough (Jazzy), the node's side is the same",
)
def test_participant_churn_leaves_memory_bounded():
    guidance = start_guidance(DOMAIN)
    try:
        churn(DOMAIN, WARM_UP, 0)
        time.sleep(2.0)
        after_warm_up = vm_rss_kb(guidance.proc.pid)
        churn(DOMAIN, CHURN, WARM_UP)
        time.sleep(5.0)
        after_churn = vm_rss_kb(guidance.proc.pid)
        growth = after_churn - after_warm_up
        print(f"VmRSS {after_warm_up} kB after {WARM_UP} participants, {after_churn} kB after {WARM_UP + CHURN}")
        assert growth < MAX_GROWTH_KB, (
            f"{CHURN} more participants grew the node by {growth} kB "
            f"({1024 * growth / CHURN:.0f} B each; {after_warm_up} -> {after_churn} kB)"
        )
        assert guidance.proc.poll() is None
    finally:
        guidance.stop()


def udp_sockets(pid):
    """(address, port) of each UDP socket the process holds, from the inodes
    of its file descriptors and /proc/net/udp."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[len("socket:[") : -1])
    bound = []
    with open(f"/proc/{pid}/net/udp") as f:
        next(f)
        for line in f:
            fields = line.split()
            if fields[9] in inodes:
                hex_addr, hex_port = fields[1].split(":")
                addr = socket.inet_ntoa(struct.pack("<I", int(hex_addr, 16)))
                bound.append((addr, int(hex_port, 16)))
    return sorted(bound)


def spdp_multicast_port(domain):
    """RTPS 2.5 9.6.2.3: PB + DG * domain + d0."""
    return 7400 + 250 * domain


def test_localhost_mode_binds_every_socket_to_loopback():
    guidance = start_guidance(DOMAIN)
    try:
        bound = udp_sockets(guidance.proc.pid)
    finally:
        guidance.stop()
    # Two multicast listeners, two unicast listeners, senders.
    assert len(bound) >= 5, bound
    assert all(addr in ("127.0.0.1", "239.255.0.1") for addr, _ in bound), bound
    assert ("239.255.0.1", spdp_multicast_port(DOMAIN)) in bound, bound


def test_subnet_mode_still_listens_on_every_interface():
    """The control: outside localhost mode the node must be reachable from
    other hosts, so its listeners stay on 0.0.0.0."""
    env = node_env(DOMAIN, ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET")
    guidance = RustNode([guidance_bin(), "--ros-args"], env=env, ready_pattern=UP_PATTERN)
    try:
        bound = udp_sockets(guidance.proc.pid)
    finally:
        guidance.stop()
    assert ("0.0.0.0", spdp_multicast_port(DOMAIN)) in bound, bound


def test_a_localhost_node_still_talks_to_rclpy():
    """Bound to loopback, discovery and data still flow both ways: rclpy
    reads the node's parameters."""
    guidance = start_guidance(DOMAIN, "-p", "lookahead_m:=37.5")
    session = RosSession(DOMAIN, "py_churn_sockets")
    try:
        assert session.get_parameters(guidance.fqn, ["lookahead_m"]) == {"lookahead_m": 37.5}
    finally:
        session.close()
        guidance.stop()
