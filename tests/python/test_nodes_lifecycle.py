"""guidance_node as a managed node, driven from rclpy the way a bring-up
(nav2's lifecycle manager, a mission executive) drives it: the five
lifecycle_msgs services under the node's name, the transition_event topic,
and what the law does across a deactivate/activate gap.

The vessel is the paper's Remark 1 with a one-step delay (as in
test_nodes_rclpy_vessel.py): it holds the heading and surge speed answered
at the start of each dt and drifts with 1 m/s toward -40 deg.

Chosen behaviour across the gap (docs/ARCHITECTURE.md, README "Lifecycle"):
inactive publishes no references while inputs keep being checked; the
learned current is kept; on activation the virtual particle restarts at the
point of the path nearest the vessel (xe = 0), nothing is integrated across
the pause. cleanup forgets the current; shutdown ends the process with 0.
"""

import math
import time

import pytest

from node_harness import (
    CURRENT_DIRECTION_DEG,
    CURRENT_SPEED,
    GAMMA_P,
    VX,
    VY,
    cross_track,
    GUIDANCE_NODE,
    NavFeed,
    Outputs,
    RosSession,
    diag_values,
    start_guidance,
)

DOMAIN = 46
DT_S = 0.1

# lifecycle_msgs/msg/State and Transition ids (rcl's default state machine).
UNCONFIGURED, INACTIVE, ACTIVE, FINALIZED = 1, 2, 3, 4
CONFIGURE, CLEANUP, ACTIVATE, DEACTIVATE = 1, 2, 3, 4


class Lifecycle:
    """The lifecycle_msgs services and transition events of one node."""

    def __init__(self, session, fqn=GUIDANCE_NODE):
        from lifecycle_msgs.msg import TransitionEvent

        self.session, self.fqn = session, fqn
        self.events = []
        self.sub = session.node.create_subscription(
            TransitionEvent, f"{fqn}/transition_event", self.events.append, 10
        )

    def destroy(self):
        self.session.node.destroy_subscription(self.sub)

    def state(self):
        from lifecycle_msgs.srv import GetState

        s = self.session.call(GetState, f"{self.fqn}/get_state", GetState.Request()).current_state
        return s.id, s.label

    def change(self, transition_id=0, label=""):
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState

        req = ChangeState.Request(transition=Transition(id=transition_id, label=label))
        return self.session.call(ChangeState, f"{self.fqn}/change_state", req).success

    def available_transitions(self):
        from lifecycle_msgs.srv import GetAvailableTransitions

        r = self.session.call(
            GetAvailableTransitions, f"{self.fqn}/get_available_transitions", GetAvailableTransitions.Request()
        )
        return [(t.transition.id, t.transition.label, t.start_state.label, t.goal_state.label)
                for t in r.available_transitions]

    def wait_events(self, n, timeout=5.0):
        """The transition events after the first `n`, once they stop coming."""
        self.session.spin_until(lambda: len(self.events) > n, timeout=timeout, what="a transition_event")
        self.session.spin_for(0.2)
        return [(e.transition.label, e.start_state.label, e.goal_state.label) for e in self.events[n:]]


class Vessel:
    """Remark 1's vessel with a one-step delay, in the paper's current."""

    def __init__(self, north=-20.0, east=10.0, psi=0.0, ur=5.0):
        self.north, self.east, self.psi, self.ur = north, east, psi, ur
        self.t = 0.0

    def run(self, feed, steps):
        """`steps` guidance steps in lockstep; returns the last answer."""
        answer = None
        for _ in range(steps):
            answer = feed.step(self.t, self.north, self.east, self.psi, self.ur)
            self.psi, self.ur = answer[0], answer[1]
            self.drift(DT_S)
        return answer

    def drift(self, dt, ur=None):
        ur = self.ur if ur is None else ur
        self.north += dt * (ur * math.cos(self.psi) + VX)
        self.east += dt * (ur * math.sin(self.psi) + VY)
        self.t += dt



@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_lifecycle_manager")
    yield s
    s.close()


@pytest.fixture
def rig(session):
    """A fresh guidance node (input_timeout 5 s, so a slow test machine
    never makes inputs stale) with outputs, inputs, diagnostics and
    lifecycle in reach."""
    from diagnostic_msgs.msg import DiagnosticArray

    guidance = start_guidance(DOMAIN, "-p", "input_timeout_s:=5.0")
    out = Outputs(session)
    feed = NavFeed(session, out)
    diags = []
    diag_sub = session.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    lc = Lifecycle(session)
    try:
        feed.wait_matched()
        yield {"guidance": guidance, "out": out, "feed": feed, "diags": diags, "lc": lc}
    finally:
        lc.destroy()
        session.node.destroy_subscription(diag_sub)
        feed.destroy()
        out.destroy()
        guidance.stop()


def next_report(session, diags):
    """The first /diagnostics status published from now on."""
    n = len(diags)
    session.spin_until(lambda: len(diags) > n, timeout=5.0, what="a /diagnostics message")
    st = diags[-1].status[0]
    return st, diag_values(st)


def assert_silent(session, out, feed, vessel, steps):
    """Inputs keep flowing for `steps` steps; not one reference comes back."""
    before = dict(out.count)
    for _ in range(steps):
        feed.send(vessel.t, vessel.north, vessel.east, vessel.psi, vessel.ur)
        session.spin_for(DT_S / 2)
        vessel.drift(DT_S)
    session.spin_for(0.3)
    assert out.count["heading_ref"] == before["heading_ref"], "heading_ref while not active"
    assert out.count["surge_ref"] == before["surge_ref"], "surge_ref while not active"
    assert out.count["tracking_error"] == before["tracking_error"]


def test_autostart_reaches_active_and_exposes_rcls_state_machine(rig, session):
    from lifecycle_msgs.srv import GetAvailableStates, GetAvailableTransitions

    lc = rig["lc"]
    assert lc.state() == (ACTIVE, "active")
    assert lc.available_transitions() == [
        (DEACTIVATE, "deactivate", "active", "deactivating"),
        (7, "shutdown", "active", "shuttingdown"),
    ]
    states = session.call(
        GetAvailableStates, f"{GUIDANCE_NODE}/get_available_states", GetAvailableStates.Request()
    ).available_states
    assert [(s.id, s.label) for s in states] == [
        (0, "unknown"), (1, "unconfigured"), (2, "inactive"), (3, "active"), (4, "finalized"),
        (10, "configuring"), (11, "cleaningup"), (12, "shuttingdown"), (13, "activating"),
        (14, "deactivating"), (15, "errorprocessing"),
    ]
    graph = session.call(
        GetAvailableTransitions, f"{GUIDANCE_NODE}/get_transition_graph", GetAvailableTransitions.Request()
    ).available_transitions
    assert len(graph) == 25
    assert sorted({t.transition.id for t in graph}) == [
        1, 2, 3, 4, 5, 6, 7, 10, 11, 12, 20, 21, 22, 30, 31, 32, 40, 41, 42, 50, 51, 52, 60, 61, 62
    ]
    # References flow from the first position.
    psi_d, u_rd, xe, ye = Vessel().run(rig["feed"], 5)
    assert math.isfinite(psi_d) and u_rd > 0.0
    st, v = next_report(session, rig["diags"])
    assert v["lifecycle_state"] == "active"
    assert "publishing no references" not in st.message


def test_deactivate_stops_references_and_activate_resumes_abeam_with_the_current_kept(rig, session):
    out, feed, lc, diags = rig["out"], rig["feed"], rig["lc"], rig["diags"]
    vessel = Vessel()
    # 120 s of simulated time: the current estimate converges (Fig. 5).
    vessel.run(feed, 1200)
    speed_before = out.latest["current/speed"].data
    direction_before = out.latest["current/direction"].data
    assert speed_before == pytest.approx(CURRENT_SPEED, abs=0.01)
    assert math.degrees(direction_before) == pytest.approx(CURRENT_DIRECTION_DEG, abs=1.0)

    n = len(lc.events)
    assert lc.change(DEACTIVATE)
    assert lc.wait_events(n) == [
        ("deactivate", "active", "deactivating"),
        ("transition_success", "deactivating", "inactive"),
    ]
    assert lc.state() == (INACTIVE, "inactive")
    # The operator takes the helm: 20 s at 3 m/s toward 90 deg off the path
    # to port, inputs still flowing. Not one reference, from the very next
    # position on.
    vessel.psi = GAMMA_P - math.pi / 2
    vessel.ur = 3.0
    assert_silent(session, out, feed, vessel, 200)
    st, v = next_report(session, diags)
    assert v["lifecycle_state"] == "inactive"
    assert st.message.startswith("inactive: publishing no references (lifecycle)"), st.message
    from diagnostic_msgs.msg import DiagnosticStatus

    assert st.level == DiagnosticStatus.OK, st.message  # commanded, not a fault; inputs are fresh
    assert float(v["position_age_s"]) < 1.5

    ye_vessel = cross_track(vessel.north, vessel.east)
    assert ye_vessel < -50.0, "the vessel is well to port of the path"
    n = len(lc.events)
    assert lc.change(label="activate")
    assert lc.wait_events(n) == [
        ("activate", "inactive", "activating"),
        ("transition_success", "activating", "active"),
    ]
    # The very next position is answered: the particle abeam the vessel
    # (xe = 0), the whole offset cross-track, the learned current unchanged.
    psi_d, u_rd, xe, ye = feed.step(vessel.t, vessel.north, vessel.east, vessel.psi, vessel.ur)
    print(f"after activation: xe = {xe:.3e} m, ye = {ye:.2f} m (vessel {ye_vessel:.2f} m off the line)")
    assert abs(xe) < 1e-6
    assert ye == pytest.approx(ye_vessel, abs=1e-6)
    session.spin_for(0.2)
    assert out.latest["current/speed"].data == pytest.approx(speed_before, abs=1e-9)
    assert out.latest["current/direction"].data == pytest.approx(direction_before, abs=1e-9)
    # And it steers back onto the path.
    vessel.psi, vessel.ur = psi_d, u_rd
    vessel.drift(DT_S)
    _, _, xe, ye = vessel.run(feed, 600)
    print(f"60 s after activation: xe = {xe:.3f} m, ye = {ye:.3f} m")
    assert abs(ye) < 1.0 and abs(xe) < 1.0


def test_cleanup_forgets_the_current_and_shutdown_exits_0(rig, session):
    out, feed, lc, diags = rig["out"], rig["feed"], rig["lc"], rig["diags"]
    vessel = Vessel()
    vessel.run(feed, 300)
    assert out.latest["current/speed"].data > 0.3
    # A transition the state does not have is refused and changes nothing.
    assert not lc.change(CLEANUP)
    assert lc.state() == (ACTIVE, "active")

    assert lc.change(DEACTIVATE) and lc.change(CLEANUP)
    assert lc.state() == (UNCONFIGURED, "unconfigured")
    assert [t[:2] for t in lc.available_transitions()] == [(CONFIGURE, "configure"), (5, "shutdown")]
    assert_silent(session, out, feed, vessel, 20)
    st, v = next_report(session, diags)
    assert v["lifecycle_state"] == "unconfigured"
    assert st.message.startswith("unconfigured: publishing no references"), st.message

    assert lc.change(CONFIGURE) and lc.change(ACTIVATE)
    feed.step(vessel.t, vessel.north, vessel.east, vessel.psi, vessel.ur)
    session.spin_for(0.2)
    # Nothing learned survives cleanup: the first estimate is zero again.
    assert out.latest["current/speed"].data == 0.0

    n = len(lc.events)
    t0 = time.monotonic()
    assert lc.change(label="shutdown")
    assert rig["guidance"].proc.wait(5.0) == 0, rig["guidance"].output()
    print(f"shutdown -> exit 0 after {time.monotonic() - t0:.2f} s")
    assert lc.wait_events(n) == [
        ("shutdown", "active", "shuttingdown"),
        ("transition_success", "shuttingdown", "finalized"),
    ]


def test_without_autostart_it_waits_unconfigured(session):
    guidance = start_guidance(DOMAIN, "-r", "__node:=los_managed", "-p", "autostart:=false",
                              expect_fqn="/vessel/los_managed")
    lc = Lifecycle(session, "/vessel/los_managed")
    out = Outputs(session)
    feed = NavFeed(session, out)
    try:
        feed.wait_matched()
        assert lc.state() == (UNCONFIGURED, "unconfigured")
        vessel = Vessel()
        assert_silent(session, out, feed, vessel, 10)
        assert lc.change(CONFIGURE)
        assert lc.state() == (INACTIVE, "inactive")
        assert_silent(session, out, feed, vessel, 10)
        assert lc.change(ACTIVATE)
        psi_d, u_rd, _, _ = vessel.run(feed, 3)
        assert math.isfinite(psi_d) and u_rd > 0.0
        # autostart is read-only: a start-up choice.
        r = session.set_parameters("/vessel/los_managed", {"autostart": True})["autostart"]
        assert not r.successful and "read" in r.reason.lower(), r.reason
    finally:
        lc.destroy()
        feed.destroy()
        out.destroy()
        guidance.stop()
