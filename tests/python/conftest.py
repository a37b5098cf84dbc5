"""Shared fixtures for the rclpy <-> Rust smoke tests.

These tests speak DDS, so they only run inside a private network namespace
(``./tests/run_all.sh`` creates one and sets ``PRIVATE_NET_INSIDE=1``).

Environment:
  ADAPTIVE_LOS_BIN_DIR  where the binaries are (default target/release;
                 tests/run_all.sh points it at the one build it makes)
  ROS_ECHO_BIN   path of the Rust example node (default:
                 $ADAPTIVE_LOS_BIN_DIR/examples/ros_echo)
"""

import os
import re
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BIN_DIR = Path(os.environ.get("ADAPTIVE_LOS_BIN_DIR", REPO / "target" / "release"))
DEFAULT_ECHO_BIN = BIN_DIR / "examples" / "ros_echo"


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        "tier2: a long test (a 'never' over hundreds of trials, a 15-minute run at 30x): "
        "tests/run_all.sh runs it in its second tier (--tier 2), on every distribution",
    )


def pytest_collection_modifyitems(config, items):
    if os.environ.get("PRIVATE_NET_INSIDE") != "1":
        skip = pytest.mark.skip(
            reason="DDS tests run only inside a private network namespace: "
            "use ./tests/run_all.sh (sets PRIVATE_NET_INSIDE=1)"
        )
        for item in items:
            item.add_marker(skip)


def _die_with_parent():
    """preexec_fn: the child gets SIGKILL when this Python process dies, so
    an interrupted or crashed test run leaves no node behind (Linux)."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except Exception:
        pass


class RustNode:
    """A Rust node process whose stdout/stderr are collected in the background."""

    def __init__(self, argv, env=None, ready_timeout=20.0, ready_pattern=r"^READY (\S+)"):
        """Starts `argv` and waits until an output line matches
        `ready_pattern` (a regex whose group 1 is the node's fully qualified
        name; default: the ros_echo example's `READY <fqn>` line)."""
        self.argv = argv
        self._ready_re = re.compile(ready_pattern)
        self.proc = subprocess.Popen(
            argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=env,
            preexec_fn=_die_with_parent,
        )
        self.lines = []
        self.ready = threading.Event()
        self.fqn = None
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        # The reader also sets `ready` at end of output (the process died),
        # so a crash is reported at once; `fqn` tells the two apart.
        if not self.ready.wait(ready_timeout) or self.fqn is None:
            self.stop()
            raise RuntimeError(
                f"{argv[0]} did not print its ready line within {ready_timeout}s; output:\n" + self.output()
            )

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))
            if not self.ready.is_set():
                m = self._ready_re.search(line)
                if m:
                    self.fqn = m.group(1)
                    self.ready.set()
        self.ready.set()

    def output(self):
        return "\n".join(self.lines)

    def stop(self, sig=signal.SIGTERM, timeout=10.0):
        """Send `sig` and return the exit code (killing it after `timeout`)."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._reader.join(2.0)
        return self.proc.returncode


def echo_bin():
    path = Path(os.environ.get("ROS_ECHO_BIN", DEFAULT_ECHO_BIN))
    if not path.exists():
        pytest.fail(f"{path} not built: run `cargo build --release --examples` (tests/run_all.sh does)")
    return str(path)


@pytest.fixture(scope="session")
def rclpy_node():
    import rclpy

    rclpy.init()
    node = rclpy.create_node("py_smoke_tester")
    yield node
    node.destroy_node()
    rclpy.shutdown()


def spin_until(node, predicate, timeout=15.0, step=None):
    """Spin `node` until `predicate()` is true; `step()` runs every cycle
    (e.g. to publish). Returns the predicate's truthy value, or fails."""
    import rclpy

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if step is not None:
            step()
        rclpy.spin_once(node, timeout_sec=0.05)
        value = predicate()
        if value:
            return value
    pytest.fail(f"condition not met within {timeout}s")


_clients = {}


def call_service(node, srv_type, name, request, timeout=15.0):
    """Call a service, reusing one client per (node, name). (A fresh
    client's first call is answered at once too: test_service_limits.py.)
    """
    import rclpy

    key = (id(node), name)
    client = _clients.get(key)
    if client is None:
        client = node.create_client(srv_type, name)
        _clients[key] = client
    assert client.wait_for_service(timeout_sec=timeout), f"service {name} not available"
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    assert future.done(), f"no response from {name} within {timeout}s"
    return future.result()
