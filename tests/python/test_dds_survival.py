"""Never alive-but-mute (issue 13, defect 1), observed from rclpy on the
closed loop of Section VI (sim time scaled by 10):

- a stop signal (50 ms, 3 s) or a debugger attach used to end RustDDS's
  event loops for good (epoll_wait is never restarted after a stop:
  EINTR). The patched RustDDS (crates/rustdds, PATCH(eintr)) retries, so
  either node rides through on the same DDS participant: no rebuild, the
  references flow again at once, the learned current is still there;
- whatever else ends a RustDDS loop (here its epoll descriptor closed under
  it by gdb: a poll error like any other), the node notices within 2 s and
  rebuilds its DDS side with its state kept.

SIGHUP ends a node cleanly.
"""
import ctypes
import math
import os
import shutil
import signal
import subprocess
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


def latest_guidance_diag(loop):
    g = [s for s in loop["diags"] if "los_guidance" in s.name]
    return g[-1]


def dds_threads(pid):
    """Names of the process's RustDDS threads (as comm shows them)."""
    names = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{tid}/comm") as f:
            name = f.read().strip()
        if name.startswith("RustDDS"):
            names.append(name)
    return sorted(names)


def event_loop_epoll_fd(pid):
    """The epoll descriptor of RustDDS's event loop: the one watching the
    most sockets (its four UDP listeners)."""
    best, best_sockets = None, 0
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            if os.readlink(f"/proc/{pid}/fd/{fd}") != "anon_inode:[eventpoll]":
                continue
            with open(f"/proc/{pid}/fdinfo/{fd}") as f:
                targets = [line.split()[1] for line in f if line.startswith("tfd:")]
        except OSError:
            continue
        sockets = 0
        for target in targets:
            try:
                sockets += os.readlink(f"/proc/{pid}/fd/{target}").startswith("socket:")
            except OSError:
                pass
        if sockets > best_sockets:
            best, best_sockets = int(fd), sockets
    assert best is not None and best_sockets >= 4, f"no event loop epoll found in {pid}"
    return best


def close_in_process(pid, fd):
    """close(fd) inside the running process, through gdb."""
    if shutil.which("gdb") is None:
        pytest.skip("gdb is not installed")
    done = subprocess.run(
        ["gdb", "-p", str(pid), "-batch", "-nx", "-ex", f"call (int)close({fd})"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    if "$1 = 0" not in done.stdout:
        pytest.skip(f"gdb could not call close() here: {done.stdout[-500:]} {done.stderr[-500:]}")


@pytest.mark.parametrize(
    "who, how",
    [
        ("guidance", "SIGSTOP 50 ms"),
        ("guidance", "SIGSTOP 3 s"),
        ("sim", "SIGSTOP 50 ms"),
        ("guidance", "debugger attach 1 s"),
    ],
)
def test_a_stopped_node_keeps_its_dds_side_and_its_state(loop, session, who, how):
    out = loop["out"]
    node = loop[who]
    ok, est = converged(out)
    assert ok, f"not converged before the stop: {est}"
    rebuilds = node.output().count(REBUILT)
    threads = dds_threads(node.proc.pid)
    assert len(threads) == 2, threads
    answers = []  # (sim clock when received, stamp answered), after the resume
    clock = [0.0]
    clock_at_stop = 0.0
    subs = []
    if how == "SIGSTOP 3 s":
        from geometry_msgs.msg import Vector3Stamped
        from rosgraph_msgs.msg import Clock

        subs = [
            session.node.create_subscription(
                Clock, "/clock", lambda m: clock.__setitem__(0, m.clock.sec + 1e-9 * m.clock.nanosec), 10
            ),
            session.node.create_subscription(
                Vector3Stamped,
                "/vessel/guidance/tracking_error",
                lambda m: answers.append((clock[0], m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)),
                100,
            ),
        ]
        session.spin_for(0.5)
    if how == "SIGSTOP 50 ms":
        stop_and_continue(node.proc, 0.05)
    elif how == "SIGSTOP 3 s":
        # Spinning through the stop, so that every answer sent before it is
        # taken before the count starts.
        clock_at_stop = clock[0]
        node.proc.send_signal(signal.SIGSTOP)
        session.spin_for(3.0)
        answers.clear()
        node.proc.send_signal(signal.SIGCONT)
    else:
        debugger_attach(node.proc.pid, 1.0)
    try:
        flow_s = references_flow_again(session, out, f"references after {who} {how}")
    except BaseException:
        print("guidance:\n" + loop["guidance"].output()[-4000:] + "\nsim:\n" + loop["sim"].output()[-4000:])
        raise
    ok, est = converged(out)
    print(f"{who} {how}: references again {flow_s:.2f} s after the resume, estimate {est}")
    if subs:
        # The first references after the resume can be ones the node had
        # computed before the stop: wait for answers to newer positions.
        session.spin_until(
            lambda: sum(1 for _, t in answers if t > clock_at_stop + 0.1) >= 10,
            timeout=10.0,
            what="answers to positions stamped after the stop",
        )
        for sub in subs:
            session.node.destroy_subscription(sub)
        # No answer to a position older than input_timeout_s (1 s of sim
        # time; the 3 s stop is 30 s of it): the backlog is dropped. Only
        # positions stamped after the stop count: an answer computed just
        # before it can leave the node after the resume (its writer was
        # stopped mid-send); heading_ref_stamped lets an autopilot tell.
        # The rclpy side's clock may lead the node's by a little: 0.5 s slack.
        ages = [c - t for c, t in answers if c > 0.0 and t > clock_at_stop + 0.1]
        stale = [a for a in ages if a >= 1.5]
        print(f"{who} {how}: {len(ages)} answers after the resume, {len(stale)} to positions older than 1.5 s (oldest {max(ages):.2f} s)")
        # The positions stamped after the stop waited in the node's socket
        # buffers and reader queues with the /clock of the same time (so
        # the node's sim clock replays the stop too): their DDS source
        # timestamps tell (QueueCheck), and none is answered.
        assert ages and not stale, (ages, node.output()[-3000:])
        session.spin_until(
            lambda: int(diag_values(latest_guidance_diag(loop)).get("dropped_late", "0")) > 0,
            timeout=5.0,
            what="the dropped backlog counted as dropped_late",
        )
    # The same DDS side carries on: both RustDDS threads, no rebuild.
    assert dds_threads(node.proc.pid) == threads
    assert node.output().count(REBUILT) == rebuilds, node.output()[-3000:]
    assert "poll failed" not in node.output(), node.output()[-3000:]
    # 20 references at 20 Hz of sim time scaled by 10 take 0.1 s; the rest
    # is the loop catching up (a 3 s stop of the sim's clock source holds
    # everything for that long, not more).
    assert flow_s < 2.0
    assert ok, f"estimate after the stop: {est}"
    assert node.proc.poll() is None


@pytest.mark.parametrize("who", ["guidance", "sim"])
def test_a_dead_dds_side_is_rebuilt_with_the_state_kept(loop, session, who):
    out = loop["out"]
    node = loop[who]
    ok, est = converged(out)
    assert ok, f"not converged before: {est}"
    rebuilds = node.output().count(REBUILT)
    close_in_process(node.proc.pid, event_loop_epoll_fd(node.proc.pid))
    noticed_s = wait_rebuilt(session, node, rebuilds + 1, f"{who} noticing its DDS event loop died")
    assert "dp_event_loop poll failed" in node.output(), node.output()[-3000:]
    try:
        flow_s = references_flow_again(session, out, f"references after {who}'s rebuild")
    except BaseException:
        print("guidance:\n" + loop["guidance"].output()[-4000:] + "\nsim:\n" + loop["sim"].output()[-4000:])
        raise
    ok, est = converged(out)
    print(f"{who}: rebuilt {noticed_s:.2f} s after gdb detached, references again {flow_s:.2f} s later, estimate {est}")
    assert noticed_s < 2.0, node.output()[-3000:]
    assert len(dds_threads(node.proc.pid)) == 2
    # The learned current survived: the first estimates after the rebuild
    # are already on the truth (a reset would start from 0 m/s).
    assert ok, f"estimate after the rebuild: {est}"
    assert node.proc.poll() is None


def test_the_rebuild_is_on_diagnostics(loop, session):
    diags = loop["diags"]
    diags.clear()
    session.spin_until(
        lambda: any("los_guidance" in s.name for s in diags), timeout=10.0, what="guidance diagnostics"
    )
    g = [s for s in diags if "los_guidance" in s.name][-1]
    # One rebuild, for the closed event loop; the stops needed none.
    assert diag_values(g)["dds_rebuilds"] == "1", diag_values(g)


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
        # 2 s at up to 2 kHz, and at least 1000 stamps however loaded the
        # machine is (a busy one sends fewer in 2 s).
        t_end = time.monotonic() + 2.0
        t_cap = t_end + 13.0
        sent = 0
        while (time.monotonic() < t_end or sent < 1000) and time.monotonic() < t_cap:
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
        assert sent >= 1000
        assert 1 <= len(lines) <= 2, lines
    finally:
        g.stop()
        s.close()
