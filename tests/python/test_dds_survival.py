"""Never alive-but-mute (issue 13, defect 1): a stop signal, a 3 s stop or
a debugger attach ends RustDDS's event loops (epoll_wait is never restarted
after a stop: EINTR), and each node must notice within 2 s and rebuild its
DDS side with its state kept. Observed from rclpy on the closed loop of
Section VI (sim time scaled by 10): after every stop the references flow
again and the learned current is still there. SIGHUP ends a node cleanly.
"""

import ctypes
import math
import os
import signal
import time

import pytest

from node_harness import Outputs, RosSession, diag_values, start_guidance, start_sim

DOMAIN = 56
TRUTH_SPEED = 1.0  # Section VI
TRUTH_DIRECTION_DEG = -40.0
REBUILT = "rebuilding the DDS side"


@pytest.fixture(scope="module")
def session():
    s = RosSession(DOMAIN, "py_survival")
    yield s
    s.close()


@pytest.fixture(scope="module")
def loop(session):
    from diagnostic_msgs.msg import DiagnosticArray

    out = Outputs(session)
    diags = []
    diag_sub = session.node.create_subscription(
        DiagnosticArray, "/diagnostics", lambda m: diags.extend(m.status), 50
    )
    guidance = start_guidance(DOMAIN, "-p", "use_sim_time:=true")
    sim = start_sim(DOMAIN, "-p", "time_scale:=10.0")
    try:
        session.spin_until(
            lambda: out.sim_time() >= 150.0,
            timeout=60.0,
            what=f"sim time reaching 150 s; got {out.sim_time():.1f} s",
        )
        yield {"out": out, "diags": diags, "guidance": guidance, "sim": sim}
    finally:
        session.node.destroy_subscription(diag_sub)
        out.destroy()
        sim.stop()
        guidance.stop()


def converged(out):
    speed = out.latest["current/speed"].data
    direction = math.degrees(out.latest["current/direction"].data)
    return abs(speed - TRUTH_SPEED) < 0.01 and abs(direction - TRUTH_DIRECTION_DEG) < 1.0, (speed, direction)


def stop_and_continue(proc, seconds):
    proc.send_signal(signal.SIGSTOP)
    time.sleep(seconds)
    proc.send_signal(signal.SIGCONT)


def debugger_attach(pid, seconds):
    """What gdb does on `attach`: PTRACE_ATTACH to every thread (each one
    stops with SIGSTOP), hold, PTRACE_DETACH them all. (strace uses
    PTRACE_SEIZE, which stops nothing.) Skips where ptrace is refused."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.ptrace.argtypes = [ctypes.c_long, ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p]
    PTRACE_ATTACH, PTRACE_DETACH, WALL = 16, 17, 0x40000000
    tids = [int(t) for t in os.listdir(f"/proc/{pid}/task")]
    attached = []
    for tid in tids:
        if libc.ptrace(PTRACE_ATTACH, tid, None, None) != 0:
            err = os.strerror(ctypes.get_errno())
            for t in attached:
                libc.ptrace(PTRACE_DETACH, t, None, None)
            pytest.skip(f"ptrace refused here: {err}")
        os.waitpid(tid, WALL)
        attached.append(tid)
    time.sleep(seconds)
    for tid in attached:
        libc.ptrace(PTRACE_DETACH, tid, None, None)


def wait_rebuilt(session, node, n, what):
    """Waits for the node's n-th rebuild line; returns the wall time it took."""
    t0 = time.monotonic()
    session.spin_until(lambda: node.output().count(REBUILT) >= n, timeout=5.0, what=what)
    return time.monotonic() - t0


def references_flow_again(session, out, what, timeout=10.0):
    """Waits for 20 new heading references; returns the wall time."""
    n0 = out.count["heading_ref"]
    t0 = time.monotonic()
    session.spin_until(lambda: out.count["heading_ref"] >= n0 + 20, timeout=timeout, what=what)
    return time.monotonic() - t0


@pytest.mark.parametrize(
    "who, how",
    [
        ("guidance", "SIGSTOP 50 ms"),
        ("guidance", "SIGSTOP 3 s"),
        ("sim", "SIGSTOP 50 ms"),
        ("guidance", "debugger attach 1 s"),
    ],
)
def test_a_stopped_node_rebuilds_dds_and_keeps_its_state(loop, session, who, how):
    out = loop["out"]
    node = loop[who]
    ok, est = converged(out)
    assert ok, f"not converged before the stop: {est}"
    rebuilds = node.output().count(REBUILT)
    if how == "SIGSTOP 50 ms":
        stop_and_continue(node.proc, 0.05)
    elif how == "SIGSTOP 3 s":
        stop_and_continue(node.proc, 3.0)
    else:
        debugger_attach(node.proc.pid, 1.0)
    noticed_s = wait_rebuilt(session, node, rebuilds + 1, f"{who} noticing its DDS side died ({how})")
    try:
        flow_s = references_flow_again(session, out, f"references after {who} {how}")
    except BaseException:
        print("guidance:\n" + loop["guidance"].output()[-4000:] + "\nsim:\n" + loop["sim"].output()[-4000:])
        raise
    ok, est = converged(out)
    print(f"{who} {how}: rebuilt after {noticed_s:.2f} s, references again {flow_s:.2f} s later, estimate {est}")
    assert noticed_s < 2.0, node.output()[-3000:]
    # The learned current survived: the first estimates after the rebuild
    # are already on the truth (a reset would start from 0 m/s).
    assert ok, f"estimate after the rebuild: {est}"
    assert node.proc.poll() is None


def test_the_rebuilds_are_on_diagnostics(loop, session):
    diags = loop["diags"]
    diags.clear()
    session.spin_until(
        lambda: any("los_guidance" in s.name for s in diags), timeout=10.0, what="guidance diagnostics"
    )
    g = [s for s in diags if "los_guidance" in s.name][-1]
    assert int(diag_values(g)["dds_rebuilds"]) >= 3, diag_values(g)


def test_sighup_ends_a_node_cleanly():
    g = start_guidance(DOMAIN + 1)
    code = g.stop(signal.SIGHUP)
    assert code == 0, g.output()
    assert "Hangup: shutting down" in g.output(), g.output()


def test_an_upstream_warning_flood_is_limited_and_counted():
    """Stamps with nanosec >= 10^9 make ros2-client warn once per message
    (defect 8): at 1 kHz for 2 s the console gets one line, and the
    diagnostics count the rest."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped

    domain = DOMAIN + 2
    s = RosSession(domain, "py_flood")
    g = start_guidance(domain)
    try:
        pub = s.node.create_publisher(PointStamped, "/vessel/nav/position", 10)
        diags = []
        s.node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diags.extend(m.status), 50)
        s.spin_until(lambda: pub.get_subscription_count() > 0, timeout=20.0, what="guidance matched")
        t_end = time.monotonic() + 2.0
        sent = 0
        while time.monotonic() < t_end:
            m = PointStamped()
            m.header.stamp.sec = 1
            m.header.stamp.nanosec = 1_500_000_000 + sent
            m.header.frame_id = "ned"
            pub.publish(m)
            sent += 1
            s.spin_once(0.0005)
        s.spin_until(
            lambda: any(
                "los_guidance" in st.name and int(diag_values(st).get("upstream_log_lines_suppressed", "0")) > 0.5 * sent
                for st in diags
            ),
            timeout=10.0,
            what="diagnostics counting the suppressed lines",
        )
        lines = [line for line in g.output().splitlines() if "fractional part" in line]
        print(f"{sent} stamps with nanosec >= 1e9: {len(lines)} console lines")
        assert sent > 1000
        assert 1 <= len(lines) <= 2, lines
    finally:
        g.stop()
        s.close()
