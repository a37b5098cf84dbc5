#!/usr/bin/env python3
"""Latency probe: the rclpy side of the end-to-end benchmark (run by
``bench/latency.py``; run it yourself only inside a private network
namespace).

DDS mode: publishes ``nav/heading``, ``nav/relative_velocity`` and then
``nav/position`` (rclpy default QoS: reliable keep-last 10) at ``--rate``
Hz from a timer, the vessel moving along the Section VI path at Ut with a
2 m cross-track offset, position stamps exactly 1/rate apart; subscribes
``guidance/tracking_error`` and matches each answer to its position by the
header stamp. With ``--with-heading-ref`` it subscribes
``guidance/heading_ref`` (std_msgs/Float64, no stamp) *instead* and pairs
each with the position sent last before it (the first heading_ref in
[send k, send k+1)); with both subscriptions the executor would run the
tracking_error callback first and delay the heading_ref timestamps. Latency = arrival of the answer in the subscription callback
minus the moment just before ``publish(position)`` (``time.perf_counter_ns``,
one process, so one clock).

UDP mode: the same timing around a datagram of the position message's size
sent to ``bench/udp_echo.py`` on 127.0.0.1 and echoed back (the physical
floor: kernel loopback plus a Python send/receive at each end).

Writes JSON: the latencies in microseconds and the losses.
"""

import argparse
import json
import math
import os
import socket
import sys
import time

GAMMA_P = math.atan2(200.0, 60.0)
UT = 5.0


def pose(k, rate):
    """Position, heading, ur of the k-th sample: on the path at Ut, 2 m to starboard."""
    s = UT * k / rate
    c, sn = math.cos(GAMMA_P), math.sin(GAMMA_P)
    return s * c - 2.0 * sn, s * sn + 2.0 * c, GAMMA_P, UT


def heading_ref_latencies(send_times, hr_times, warmup):
    """Per step after the warm-up, the first heading_ref after its position
    was sent and before the next one was, in us (times in ns)."""
    hr_us, j = [], 0
    hr_times = sorted(hr_times)
    for k, t0 in enumerate(send_times):
        t_next = send_times[k + 1] if k + 1 < len(send_times) else float("inf")
        while j < len(hr_times) and hr_times[j] < t0:
            j += 1
        if j < len(hr_times) and hr_times[j] < t_next and k >= warmup:
            hr_us.append((hr_times[j] - t0) / 1000.0)
    return hr_us


def run_dds(a):
    import rclpy
    from rclpy.node import Node
    from geometry_msgs.msg import PointStamped, TwistStamped, Vector3Stamped
    from std_msgs.msg import Float64

    rclpy.init()
    node = Node("latency_probe")
    ns = a.ns.rstrip("/")
    pub_pos = node.create_publisher(PointStamped, f"{ns}/nav/position", 10)
    pub_hdg = node.create_publisher(Float64, f"{ns}/nav/heading", 10)
    pub_vel = node.create_publisher(TwistStamped, f"{ns}/nav/relative_velocity", 10)
    sent = {}
    lat_us = []
    late = [0]
    state = dict(k=0, measuring=False, done=False)
    total = a.warmup + a.count
    base_s = 1000  # stamps start at 1000 s, exactly 1/rate apart

    def on_answer(msg):
        t = time.perf_counter_ns()
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        t0 = sent.pop(key, None)
        if t0 is None:
            late[0] += 1
            return
        k, t0 = t0
        if k >= a.warmup:
            lat_us.append((t - t0) / 1000.0)

    if not a.with_heading_ref:
        node.create_subscription(Vector3Stamped, f"{ns}/guidance/tracking_error", on_answer, 10)
    # heading_ref has no stamp: its callback times are kept and paired with
    # the positions afterwards (the first one in [send k, send k+1)).
    hr_times = []
    if a.with_heading_ref:
        node.create_subscription(Float64, f"{ns}/guidance/heading_ref",
                                 lambda m: hr_times.append(time.perf_counter_ns()), 10)
    send_times = []

    # Wait for discovery both ways.
    deadline = time.monotonic() + a.match_timeout
    while time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
        if (pub_pos.get_subscription_count() > 0 and pub_hdg.get_subscription_count() > 0
                and pub_vel.get_subscription_count() > 0
                and node.count_publishers(f"{ns}/guidance/tracking_error") > 0):
            break
    else:
        print("latency_probe: target not matched", file=sys.stderr)
        return dict(error="not matched")
    t_end = time.monotonic() + 0.5
    while time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)

    hdg, vel, pos = Float64(), TwistStamped(), PointStamped()
    pos.header.frame_id = "ned"
    vel.header.frame_id = "base_link_frd"

    def tick():
        k = state["k"]
        if k >= total:
            state["done"] = True
            return
        x, y, psi, ur = pose(k, a.rate)
        ns_total = (base_s * a.rate + k) * 1_000_000_000 // a.rate
        sec, nsec = divmod(ns_total, 1_000_000_000)
        hdg.data = psi
        vel.header.stamp.sec, vel.header.stamp.nanosec = sec, nsec
        vel.twist.linear.x = ur
        pos.header.stamp.sec, pos.header.stamp.nanosec = sec, nsec
        pos.point.x, pos.point.y = x, y
        pub_hdg.publish(hdg)
        pub_vel.publish(vel)
        t0 = time.perf_counter_ns()
        sent[(sec, nsec)] = (k, t0)
        send_times.append(t0)
        pub_pos.publish(pos)
        state["k"] = k + 1

    timer = node.create_timer(1.0 / a.rate, tick)
    while not state["done"]:
        rclpy.spin_once(node, timeout_sec=0.1)
    timer.cancel()
    t_end = time.monotonic() + 1.0
    while time.monotonic() < t_end and sent:
        rclpy.spin_once(node, timeout_sec=0.05)
    lost = sum(1 for k, _ in sent.values() if k >= a.warmup)
    node.destroy_node()
    rclpy.shutdown()
    hr_us = heading_ref_latencies(send_times, hr_times, a.warmup)
    return dict(latency_us=lat_us, lost=lost, unmatched=late[0], heading_ref_us=hr_us)


def run_zenoh(a):
    """The DDS mode's schedule and timing over Zenoh, as a C++ rmw_zenoh node
    would speak it (tests/python/zenoh_harness.py: keys with the real type
    hash, CDR, attachments): a peer of the router at --zenoh-endpoint, with
    rmw_zenoh's session defaults, so samples go peer to peer as between
    nodes."""
    import threading

    import zenoh

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "python"))
    import zenoh_harness as zh

    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    conf = zenoh.Config.from_json5(
        '{mode: "peer", listen: {endpoints: ["tcp/127.0.0.1:0"]}, scouting: {multicast: {enabled: false},'
        ' gossip: {enabled: true, multihop: false, autoconnect: {router: [], peer: ["router", "peer"]}}}}'
    )
    conf.insert_json5("connect/endpoints", f'["{a.zenoh_endpoint}"]')
    session = zenoh.open(conf)
    ns = a.ns.strip("/")
    key = lambda topic, pkg, name: zh.data_key(domain, f"{ns}/{topic}", pkg, "msg", name)  # noqa: E731
    pub_pos = session.declare_publisher(key("nav/position", "geometry_msgs", "PointStamped"))
    pub_hdg = session.declare_publisher(key("nav/heading", "std_msgs", "Float64"))
    pub_vel = session.declare_publisher(key("nav/relative_velocity", "geometry_msgs", "TwistStamped"))
    sent, lat_us, late, hr_times, send_times = {}, [], [0], [], []
    lock = threading.Lock()

    def on_answer(sample):
        t = time.perf_counter_ns()
        stamp, _, _ = zh.vector3_stamped(sample.payload.to_bytes())
        sec = int(stamp // 1)
        k_ns = (sec, int(round((stamp - sec) * 1e9)))
        with lock:
            t0 = sent.pop(k_ns, None)
        if t0 is None:
            late[0] += 1
            return
        k, t0 = t0
        if k >= a.warmup:
            lat_us.append((t - t0) / 1000.0)

    if a.with_heading_ref:
        sub = session.declare_subscriber(f"{domain}/{ns}/guidance/heading_ref/*/*",
                                         lambda s: hr_times.append(time.perf_counter_ns()))
    else:
        sub = session.declare_subscriber(f"{domain}/{ns}/guidance/tracking_error/*/*", on_answer)

    # Matched: the target's reader of nav/position and writer of the answer
    # are in the graph (liveliness tokens).
    deadline = time.monotonic() + a.match_timeout
    answer = "heading_ref" if a.with_heading_ref else "tracking_error"
    while time.monotonic() < deadline:
        keys = zh.liveliness_keys(session, domain, timeout=1.0)
        if any(f"/MS/" in k and f"%{ns}%nav%position/" in k for k in keys) and any(
            "/MP/" in k and f"%{ns}%guidance%{answer}/" in k for k in keys
        ):
            break
        time.sleep(0.1)
    else:
        print("latency_probe: target not matched", file=sys.stderr)
        return dict(error="not matched")
    time.sleep(0.5)

    total = a.warmup + a.count
    base_s = 1000
    period = 1.0 / a.rate
    nxt = time.monotonic()
    for k in range(total):
        x, y, psi, ur = pose(k, a.rate)
        ns_total = (base_s * a.rate + k) * 1_000_000_000 // a.rate
        sec, nsec = divmod(ns_total, 1_000_000_000)
        t_s = sec + nsec * 1e-9
        w = zh.CdrWriter()
        w.f64(psi)
        pub_hdg.put(w.finish(), attachment=zh.attachment(k + 1))
        w = zh.CdrWriter()
        w.header(t_s, "base_link_frd")
        for v in (ur, 0.0, 0.0, 0.0, 0.0, 0.0):
            w.f64(v)
        pub_vel.put(w.finish(), attachment=zh.attachment(k + 1))
        w = zh.CdrWriter()
        w.header(t_s, "ned")
        for v in (x, y, 0.0):
            w.f64(v)
        payload = w.finish()
        t0 = time.perf_counter_ns()
        with lock:
            sent[(sec, nsec)] = (k, t0)
        send_times.append(t0)
        pub_pos.put(payload, attachment=zh.attachment(k + 1))
        nxt += period
        delay = nxt - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    t_end = time.monotonic() + 1.0
    while time.monotonic() < t_end and sent:
        time.sleep(0.05)
    lost = sum(1 for k, _ in sent.values() if k >= a.warmup)
    sub.undeclare()
    session.close()
    hr_us = heading_ref_latencies(send_times, hr_times, a.warmup)
    return dict(latency_us=lat_us, lost=lost, unmatched=late[0], heading_ref_us=hr_us)


def run_udp(a):
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(1.0)
    payload = bytes(64)  # about a serialized PointStamped
    peer = ("127.0.0.1", a.udp_port)
    # Wait for the echo server.
    for _ in range(100):
        try:
            sock.sendto(b"ping", peer)
            sock.recvfrom(2048)
            break
        except (socket.timeout, ConnectionRefusedError):
            time.sleep(0.05)
    lat_us, lost = [], 0
    period = 1.0 / a.rate
    nxt = time.monotonic()
    for k in range(a.warmup + a.count):
        nxt += period
        t0 = time.perf_counter_ns()
        sock.sendto(payload, peer)
        try:
            sock.recvfrom(2048)
            t1 = time.perf_counter_ns()
            if k >= a.warmup:
                lat_us.append((t1 - t0) / 1000.0)
        except socket.timeout:
            lost += k >= a.warmup
        delay = nxt - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    return dict(latency_us=lat_us, lost=lost, unmatched=0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mode", choices=["dds", "zenoh", "udp"], default="dds")
    ap.add_argument("--zenoh-endpoint", default="tcp/127.0.0.1:7447", help="the router (zenoh mode)")
    ap.add_argument("--rate", type=int, default=20)
    ap.add_argument("--count", type=int, default=600)
    ap.add_argument("--warmup", type=int, default=40)
    ap.add_argument("--ns", default="/vessel")
    ap.add_argument("--udp-port", type=int, default=47999)
    ap.add_argument("--match-timeout", type=float, default=30.0)
    ap.add_argument("--with-heading-ref", action="store_true",
                    help="time guidance/heading_ref instead of tracking_error (paired by time window)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    if os.environ.get("PRIVATE_NET_INSIDE") != "1":
        sys.exit("latency_probe: run inside a private network namespace (bench/latency.sh)")
    res = {"udp": run_udp, "zenoh": run_zenoh, "dds": run_dds}[a.mode](a)
    res.update(rate=a.rate, count=a.count, warmup=a.warmup, mode=a.mode)
    with open(a.out, "w") as f:
        json.dump(res, f)
    return 0 if "error" not in res else 1


if __name__ == "__main__":
    sys.exit(main())
