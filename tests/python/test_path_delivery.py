"""The path command is never lost.

- A fresh rclpy publisher with the default QoS (reliable, volatile,
  depth 10) publishes one nav_msgs/Path as soon as it matches the guidance
  node: accepted 10 of 10 times (with the old best-effort subscription,
  1 in 10 was).
- A latched (transient-local) path published before the guidance node
  starts is picked up at start.
- A default rclpy publisher of the path meets no reader it cannot serve:
  no "incompatible QoS" event on its side (the node makes its
  transient-local reader only once it discovers a latched writer).
- Every path is acknowledged on the latched guidance/path_status, with
  the path's own stamp; a rejected one says why.
"""

import pytest

from node_harness import (
    GUIDANCE_NODE,
    RosSession,
    diag_values,
    latched_qos,
    make_path,
    path_status_for,
    start_guidance,
)

DOMAIN = 53
# Its own domain: the endpoints of the nodes stopped in this module's
# other tests stay in rclpy's graph for a while (a transient-local reader
# among them), and would be what the publisher meets.
FRESH_DOMAIN = 57


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_path_sender")
    yield s
    s.close()


class StatusWatch:
    def __init__(self, session):
        from diagnostic_msgs.msg import DiagnosticStatus

        self.session = session
        self.got = []
        self.sub = session.node.create_subscription(
            DiagnosticStatus, "/vessel/guidance/path_status", self.got.append, latched_qos()
        )

    def for_stamp(self, stamp, timeout=10.0):
        return self.session.spin_until(lambda: path_status_for(self.got, stamp), timeout=timeout, what=f"path_status for stamp {stamp.sec}.{stamp.nanosec}")

    def destroy(self):
        self.session.node.destroy_subscription(self.sub)


@pytest.mark.tier2
def test_one_shot_paths_right_after_discovery_are_never_lost(session):
    from diagnostic_msgs.msg import DiagnosticStatus
    from nav_msgs.msg import Path

    watch = StatusWatch(session)
    guidance = start_guidance(DOMAIN)
    try:
        accepted = 0
        for k in range(10):
            # A new publisher each time: a new DDS writer, discovered anew.
            pub = session.node.create_publisher(Path, "/vessel/guidance/path", 10)
            points = [(0.0, 10.0 * k), (100.0, 10.0 * k + 50.0)]
            msg = make_path(points, 100.0 + k)
            session.spin_until(lambda: pub.get_subscription_count() > 0, timeout=20.0, what="matched")
            pub.publish(msg)
            status = watch.for_stamp(msg.header.stamp)
            assert status.level == DiagnosticStatus.OK, status.message
            wp = session.get_parameters(GUIDANCE_NODE, ["waypoints"])["waypoints"]
            assert wp == [c for p in points for c in p]
            accepted += 1
            session.node.destroy_publisher(pub)
        print(f"one-shot paths accepted: {accepted} of 10")
        assert accepted == 10
        # A path the node cannot take: acknowledged as rejected, old path kept.
        pub = session.node.create_publisher(Path, "/vessel/guidance/path", 10)
        bad = make_path([(5.0, 5.0)], 200.0)
        session.spin_until(lambda: pub.get_subscription_count() > 0, timeout=20.0, what="matched")
        pub.publish(bad)
        status = watch.for_stamp(bad.header.stamp)
        assert status.level == DiagnosticStatus.ERROR and status.message.startswith("rejected"), status.message
        wp = session.get_parameters(GUIDANCE_NODE, ["waypoints"])["waypoints"]
        assert wp == [0.0, 90.0, 100.0, 140.0]
        session.node.destroy_publisher(pub)
    finally:
        watch.destroy()
        assert guidance.stop() == 0, guidance.output()


def test_a_latched_path_published_before_the_node_starts_is_taken(session):
    from diagnostic_msgs.msg import DiagnosticStatus
    from nav_msgs.msg import Path

    pub = session.node.create_publisher(Path, "/vessel/guidance/path", latched_qos())
    points = [(-10.0, 0.0), (-10.0, 300.0), (200.0, 300.0)]
    # REP 105 map frame: x East, y North.
    msg = make_path([(e, n) for n, e in points], 321.5, frame_id="map")
    pub.publish(msg)
    session.spin_for(0.5)
    watch = StatusWatch(session)
    guidance = start_guidance(DOMAIN)
    try:
        status = watch.for_stamp(msg.header.stamp, timeout=15.0)
        assert status.level == DiagnosticStatus.OK, status.message
        assert diag_values(status)["frame_id"] == "map"
        wp = session.get_parameters(GUIDANCE_NODE, ["waypoints"])["waypoints"]
        assert wp == [c for p in points for c in p]
        # Taken once, although both path subscriptions match a latched writer.
        session.spin_for(1.0)
        taken = [s for s in watch.got if diag_values(s).get("stamp_sec") == "321"]
        assert len(taken) == 1, taken
    finally:
        watch.destroy()
        session.node.destroy_publisher(pub)
        assert guidance.stop() == 0, guidance.output()


def test_a_default_rclpy_path_publisher_sees_no_incompatible_qos():
    from diagnostic_msgs.msg import DiagnosticStatus
    from nav_msgs.msg import Path
    from rclpy.event_handler import PublisherEventCallbacks

    incompatible = []
    session = RosSession(FRESH_DOMAIN, "py_default_path_pub")
    watch = StatusWatch(session)
    guidance = start_guidance(FRESH_DOMAIN)
    pub = None
    try:
        # rclpy's default handler logs the WARN on this event; count it instead.
        callbacks = PublisherEventCallbacks(incompatible_qos=incompatible.append)
        pub = session.node.create_publisher(Path, "/vessel/guidance/path", 10, event_callbacks=callbacks)
        msg = make_path([(0.0, 0.0), (50.0, 50.0)], 400.0)
        # Sent until acknowledged (the node takes a repeated path once).
        status = None
        for _ in range(40):
            pub.publish(msg)
            session.spin_for(0.25)
            status = path_status_for(watch.got, msg.header.stamp)
            if status is not None:
                break
        assert status is not None, [s.message for s in watch.got]
        assert status.level == DiagnosticStatus.OK, status.message
        # Several of the node's looks for a latched writer (every 0.25 s).
        session.spin_for(2.0)
        print(f"incompatible QoS events on a default publisher: {len(incompatible)}")
        assert incompatible == []
    finally:
        watch.destroy()
        if pub is not None:
            session.node.destroy_publisher(pub)
        session.close()
        assert guidance.stop() == 0, guidance.output()
