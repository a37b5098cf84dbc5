"""guidance_node's parameter services as `ros2 param` uses them, over DDS
(issue 24):

- a fresh client's first call, sent the moment the service is seen (as a
  new `ros2 param get` process does), is answered within 0.5 s, 20 times in
  a row. It took 3.0 s, every time: our preemptive ACKNACK was based at 1,
  which Fast DDS does not read as preemptive, so the request dropped before
  we had matched its writer waited for the next heartbeat (3 s).
  crates/rustdds: PATCH(preemptive-acknack-base-zero).
- a reply too large for one UDP datagram (about 100 kB: 2000 names) is
  refused with an empty reply at once, and every client matched at the time
  is answered after it. It was never answered, and every matched client
  waited behind it for good: Fast DDS never takes a fragmented sample with
  inline QoS, as every reply has (endpoints::MAX_DDS_REPLY_BYTES).
- on a link with a 1500-byte MTU (loopback set to 1500 in a nested network
  namespace, as an Ethernet or Wi-Fi link), a 48 kB reply is answered. Any
  reply over 1.4 kB stalled the service there, because RustDDS fragmented
  at the path MTU; it now sends a service sample as one datagram and IP
  fragments it. crates/rustdds: PATCH(unfragmented-replies).
"""

import os
import subprocess
import sys
import time

import pytest

from node_harness import GUIDANCE_NODE, RosSession, start_guidance

DOMAIN = 74
FIRST_CALL_LIMIT_S = 0.5


def _get_parameters(names):
    from rcl_interfaces.srv import GetParameters

    req = GetParameters.Request()
    req.names = names
    return req


def _call(executor, client, names, timeout):
    """(seconds, number of values or None when unanswered)."""
    t0 = time.monotonic()
    future = client.call_async(_get_parameters(names))
    executor.spin_until_future_complete(future, timeout_sec=timeout)
    answered = future.done() and future.result() is not None
    return time.monotonic() - t0, (len(future.result().values) if answered else None)


@pytest.fixture(scope="module")
def guidance():
    node = start_guidance(DOMAIN)
    yield node
    node.stop()


def test_a_fresh_clients_first_call_is_answered_at_once(guidance):
    from rcl_interfaces.srv import GetParameters

    times = []
    for i in range(20):
        s = RosSession(DOMAIN, f"fresh_param_client_{i}")
        try:
            client = s.node.create_client(GetParameters, f"{GUIDANCE_NODE}/get_parameters")
            # Send the moment the service is seen: the request then reaches
            # the node before it has matched the new request writer.
            deadline = time.monotonic() + 10.0
            while not client.service_is_ready():
                assert time.monotonic() < deadline, "get_parameters never seen"
                time.sleep(0.001)
            elapsed, n = _call(s.executor, client, ["kx"], timeout=5.0)
            assert n == 1, f"client {i}: no answer within 5 s"
            times.append(elapsed)
        finally:
            s.close()
    print(f"first calls: max {max(times) * 1e3:.1f} ms, median {sorted(times)[10] * 1e3:.1f} ms")
    assert max(times) < FIRST_CALL_LIMIT_S, [round(t, 3) for t in times]


def _clients(s, n):
    """`n` get_parameters clients on session `s`, each seen the service."""
    from rcl_interfaces.srv import GetParameters

    clients = [s.node.create_client(GetParameters, f"{GUIDANCE_NODE}/get_parameters") for _ in range(n)]
    for c in clients:
        assert c.wait_for_service(timeout_sec=10.0)
    return clients


def test_a_reply_too_large_for_dds_is_refused_and_blocks_no_one(guidance):
    s = RosSession(DOMAIN, "large_reply_client")
    try:
        *others, big = _clients(s, 4)
        for c in others:
            assert _call(s.executor, c, ["kx"], timeout=5.0)[1] == 1

        # 2000 values: 96008 bytes of CDR, over one UDP datagram.
        elapsed, n = _call(s.executor, big, ["kx"] * 2000, timeout=8.0)
        assert n == 0, f"expected the empty refusal within 8 s, got {n} after {elapsed:.1f} s"
        for i, c in enumerate([*others, big]):
            assert _call(s.executor, c, ["kx"], timeout=5.0)[1] == 1, f"client {i} not answered after it"
        # Under the limit, a large reply is delivered: 1300 values, 62 kB.
        assert _call(s.executor, big, ["kx"] * 1300, timeout=8.0)[1] == 1300
    finally:
        s.close()
    out = guidance.output()
    assert "get_parameters: the reply would be" in out and "refused with an empty reply" in out, out[-2000:]


def _mtu_1500_probe():
    """Run inside a nested network namespace whose loopback has a 1500-byte
    MTU: start the node, ask for 1000 values (48 kB) and print the result."""
    g = start_guidance(DOMAIN)
    s = RosSession(DOMAIN, "mtu_client")
    try:
        a, b = _clients(s, 2)
        results = [
            _call(s.executor, a, ["kx"], 5.0)[1],
            _call(s.executor, b, ["kx"] * 1000, 8.0)[1],
            _call(s.executor, a, ["kx"], 5.0)[1],
        ]
        print("RESULTS", *results, flush=True)
    finally:
        s.close()
        g.stop()


def test_on_a_1500_byte_mtu_a_48_kb_reply_is_answered():
    script = (
        "set -e; ip link set lo up mtu 1500; ip link set lo multicast on; "
        "ip route add 224.0.0.0/4 dev lo 2>/dev/null || true; "
        'exec "$0" "$1" --mtu-probe'
    )
    try:
        proc = subprocess.run(
            ["unshare", "--net", "--", "bash", "-c", script, sys.executable, __file__],
            capture_output=True,
            text=True,
            timeout=90,
            env={**os.environ, "PYTHONPATH": os.path.dirname(__file__)},
        )
    except FileNotFoundError:
        pytest.skip("needs unshare (util-linux)")
    if "Operation not permitted" in proc.stderr and "RESULTS" not in proc.stdout:
        pytest.skip(f"cannot make a nested network namespace here: {proc.stderr.strip()[-200:]}")
    line = [l for l in proc.stdout.splitlines() if l.startswith("RESULTS")]
    assert line, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert line[0].split()[1:] == ["1", "1000", "1"], line[0]


if __name__ == "__main__" and "--mtu-probe" in sys.argv:
    _mtu_1500_probe()
