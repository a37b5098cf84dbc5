"""Where one DDS round trip's time goes, message by message, from a kernel
trace (perf sched and syscall tracepoints) of the latency probe and the
target. Run through ``bench/hop_timeline.sh``, which records the trace
inside a private network namespace and calls this on ``perf script``'s
output.

Per step of the probe (heading, velocity, then position, at 20 Hz), the
trace gives, in order:

  A  position sent      the probe's sendmsg of the position returns
     -> in RustDDS      the target's RustDDS thread has read it (recvmsg)
  B  -> node publishes  the target's own thread rings its first publication
                        (its eventfd write to the RustDDS event loop)
  C  -> answer on wire  RustDDS's sendto of the answer datagram
  D  -> in Fast DDS     the probe's Fast DDS receive thread has read it
  E  -> probe awake     the probe's Python thread returns from its futex

A + B + C is the target's share (its DDS receive path, the node, its DDS
send path); D + E and the probe's callback after E are Fast DDS and rclpy.
The datagram sizes are found in the trace: the position is the last of the
probe's three sends per step, the answer the commonest datagram RustDDS
sends within 5 ms of a position.
"""

import argparse
import collections
import json
import re
import statistics
import sys

SENDMSG, SENDTO, RECVFROM, RECVMSG, WRITE, FUTEX = 46, 44, 45, 47, 1, 202
LINE = re.compile(r"^\s*(.+?)\s+(\d+)/(\d+)\s+\[(\d+)\]\s+([\d.]+):\s+(\S+):\s+(.*)$")
SEGMENTS = ["A position sent -> in RustDDS", "B -> node publishes", "C -> answer on the wire",
            "D -> in the probe's Fast DDS", "E -> probe's Python awake"]


def syscalls(path):
    """(enter_us, exit_us, comm, pid, tid, nr, ret) of every completed syscall."""
    pending, out = {}, []
    for line in open(path, errors="replace"):
        m = LINE.match(line)
        if not m:
            continue
        comm, pid, tid, _cpu, t, event, rest = m.groups()
        t_us, tid = float(t) * 1e6, int(tid)
        if event == "raw_syscalls:sys_enter":
            pending[tid] = (int(rest.split()[1]), t_us)
        elif event == "raw_syscalls:sys_exit":
            nr, ret = int(rest.split()[1]), int(rest.split("=")[1])
            if pending.get(tid, (None,))[0] == nr:
                out.append((pending[tid][1], t_us, comm.strip(), int(pid), tid, nr, ret))
            pending.pop(tid, None)
    return sorted(out, key=lambda r: r[1])


def analyse(recs, target_pid, probe_pid):
    probe_main = [r for r in recs if r[4] == probe_pid]
    sends = [r for r in probe_main if r[5] == SENDMSG and r[6] > 0]
    # Steps: bursts of the probe's sends, 50 ms apart at 20 Hz.
    bursts, cur = [], []
    for r in sends:
        if cur and r[1] - cur[-1][1] > 10_000:
            bursts.append(cur)
            cur = []
        cur.append(r)
    if cur:
        bursts.append(cur)
    bursts = [b for b in bursts if len(b) >= 3]
    if not bursts:
        sys.exit("hop_timeline: no probe steps in the trace")
    pos_size = collections.Counter(b[-1][6] for b in bursts).most_common(1)[0][0]
    dds = [r for r in recs if r[3] == target_pid and r[4] != target_pid]
    node = [r for r in recs if r[4] == target_pid]
    probe_other = [r for r in recs if r[3] == probe_pid and r[4] != probe_pid]
    answers = collections.Counter()
    for b in bursts:
        t0 = b[-1][1]
        answers.update(r[6] for r in dds if r[5] == SENDTO and r[6] > 64 and t0 < r[0] < t0 + 5000)
    if not answers:
        sys.exit("hop_timeline: the target sent no answer datagram after a position")
    ans_size = answers.most_common(1)[0][0]

    def first(rows, after, pred):
        for r in rows:
            if r[1] > after and pred(r):
                return r
        return None

    segs = {k: [] for k in SEGMENTS}
    total = []
    for b in bursts:
        t0 = b[-1][1]
        a = first(dds, t0, lambda r: r[5] == RECVMSG and r[6] == pos_size)
        if not a or a[1] > t0 + 20_000:
            continue
        bb = first(node, a[1], lambda r: r[5] == WRITE and r[6] == 8)
        if not bb:
            continue
        c = first(dds, bb[0], lambda r: r[5] == SENDTO and r[6] == ans_size)
        if not c:
            continue
        d = first(probe_other, c[0], lambda r: r[5] in (RECVFROM, RECVMSG) and r[6] == ans_size)
        if not d:
            continue
        e = first(probe_main, d[1], lambda r: r[5] == FUTEX)
        if not e or e[1] > t0 + 20_000:
            continue
        for k, v in zip(SEGMENTS, (a[1] - t0, bb[0] - a[1], c[0] - bb[0], d[1] - c[0], e[1] - d[1])):
            segs[k].append(v)
        total.append(e[1] - t0)
    return dict(steps=len(bursts), traced=len(total), position_bytes=pos_size, answer_bytes=ans_size,
                segments_us=segs, to_probe_awake_us=total)


def summary(res):
    def q(v, p):
        return sorted(v)[min(len(v) - 1, int(len(v) * p))]
    rows = []
    # The target's share per step (the median of the sums, not the sum of
    # the medians), as BENCHMARKS.md's A+B+C column.
    a, b, c = (res["segments_us"][k] for k in SEGMENTS[:3])
    share = [x + y + z for x, y, z in zip(a, b, c)]
    extra = [("A+B+C the target's share", share), ("to the probe's Python awake", res["to_probe_awake_us"])]
    for k, v in list(res["segments_us"].items()) + extra:
        if v:
            rows.append((k, statistics.median(v), q(v, 0.9)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("trace", help="perf script output (--ns -F comm,pid,tid,cpu,time,event,trace)")
    ap.add_argument("--target-pid", type=int, required=True)
    ap.add_argument("--probe-pid", type=int, required=True)
    ap.add_argument("--probe-json", help="the probe's result, for its own latency figure")
    ap.add_argument("--label", default="")
    ap.add_argument("--out", help="write the segments as JSON here")
    a = ap.parse_args()
    res = analyse(syscalls(a.trace), a.target_pid, a.probe_pid)
    if a.probe_json:
        with open(a.probe_json) as f:
            lat = json.load(f).get("latency_us", [])
        res["probe_latency_us_median"] = statistics.median(lat) if lat else None
    res["label"] = a.label
    print(f"{a.label}: {res['traced']} of {res['steps']} steps traced "
          f"(position {res['position_bytes']} B, answer {res['answer_bytes']} B)")
    print("| segment | median (us) | p90 (us) |\n|---|---:|---:|")
    for k, med, p90 in summary(res):
        print(f"| {k} | {med:.0f} | {p90:.0f} |")
    if res.get("probe_latency_us_median"):
        print(f"| the probe's own figure (callback), whole run | {res['probe_latency_us_median']:.0f} | |")
    if a.out:
        with open(a.out, "w") as f:
            json.dump(res, f)


if __name__ == "__main__":
    main()
