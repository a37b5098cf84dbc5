#!/usr/bin/env python3
"""What SROS2 costs (issue 15): position -> heading_ref latency, and the
guidance node's CPU and memory, with DDS Security (the keystore of
launch_scripts/sros2_keystore.py, ROS_SECURITY_STRATEGY=Enforce) and
without, same binaries, same harness, same run. Run through
`bench/security.sh` (private network namespace). Rounds alternate the two.

The probe is examples/sros2_probe.rs `--latency N`, the sensors' side in
Rust (rclpy from PyPI cannot speak DDS Security): it publishes heading,
relative velocity and then position at 20 Hz and times the heading_ref
that answers from just before the position's publish. Secure, it holds the
/vessel/vessel_sim enclave (which may publish the inputs). CPU = utime +
stime of guidance_node over the probe's measured steps, in % of one core;
RSS its VmRSS at the end. The time to the first answer (start of the
guidance node to the probe's first match) shows the handshake.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

PROBE = os.path.join(bl.RELEASE, "examples", "sros2_probe")
KEYSTORE_SCRIPT = os.path.join(bl.ROOT, "launch_scripts", "sros2_keystore.py")


def summary(lat):
    q = statistics.quantiles(lat, n=100)
    return dict(n=len(lat), median=statistics.median(lat), p90=q[89], p99=q[98], max=max(lat))


def run_one(secure, keystore, rounds, domain, logdir, label):
    e = bl.env(domain)
    e["RUST_LOG"] = "warn,rustdds=error,ros2_client=error,adaptive_los=info"
    if secure:
        e.update(ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce", ROS_SECURITY_KEYSTORE=keystore)
    t_start = time.monotonic()
    guidance = bl.Proc([bl.GUIDANCE_NODE, "--ros-args", "--enclave", "/vessel/los_guidance", *bl.GUIDANCE_PARAMS], e,
                       os.path.join(logdir, f"guidance_{label}.log"))
    if not guidance.wait_ready(" up: ", timeout=30):
        raise RuntimeError(f"guidance_node did not start: {guidance.log_path}")
    pe = dict(e, ROS_SECURITY_ENCLAVE_OVERRIDE="/vessel/vessel_sim")
    probe_log = os.path.join(logdir, f"probe_{label}.log")
    cpu = {}

    def sample_cpu():
        # From the probe's READY + match + 2 s warm-up to its end.
        while "READY" not in open(probe_log).read():
            time.sleep(0.05)
        time.sleep(3.0)
        cpu["t0"], cpu["ticks0"] = time.monotonic(), bl.cpu_ticks(guidance.pid)
        while probe.alive():
            cpu["t1"], cpu["ticks1"] = time.monotonic(), bl.cpu_ticks(guidance.pid)
            cpu["rss_kb"] = bl.memory_kb(guidance.pid)[0]
            time.sleep(0.2)

    probe = bl.Proc([PROBE, "--ros-args", "--", "--latency", str(rounds)], pe, probe_log)
    th = threading.Thread(target=sample_cpu, daemon=True)
    th.start()
    probe.p.wait(timeout=rounds / 20.0 + 120.0)
    th.join(5.0)
    guidance.stop()
    probe.stop()
    text = open(probe_log).read()
    line = next((ln for ln in text.splitlines() if ln.startswith("LATENCY ")), None)
    if line is None:
        raise RuntimeError(f"probe gave no result: {probe_log}")
    doc = json.loads(line[len("LATENCY "):])
    if "error" in doc:
        raise RuntimeError(f"{label}: {doc['error']}")
    s = summary(doc["lat_us"])
    s["lost"] = doc["lost"]
    s["cpu_percent"] = 100.0 * (cpu["ticks1"] - cpu["ticks0"]) / bl.CLK_TCK / (cpu["t1"] - cpu["t0"])
    s["rss_mb"] = cpu["rss_kb"] / 1024
    s["wall_s"] = time.monotonic() - t_start
    return s


def main():
    ap = argparse.ArgumentParser(description="SROS2 on and off: latency, CPU, memory")
    ap.add_argument("--seconds", type=float, default=30.0, help="measured seconds per run (20 Hz)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "target", "bench", "security.json"))
    a = ap.parse_args()
    bl.require_private_net()
    logdir = os.path.join(bl.ROOT, "target", "bench", "security_logs")
    os.makedirs(logdir, exist_ok=True)
    keystore = os.path.join(tempfile.mkdtemp(prefix="sros2_bench_"), "keystore")
    subprocess.run([sys.executable, KEYSTORE_SCRIPT, keystore, "--domain", "90-99"], check=True,
                   stdout=subprocess.DEVNULL)
    pooled = {}
    run = 0
    for rnd in range(a.rounds):
        for secure in ((False, True) if rnd % 2 == 0 else (True, False)):
            domain = 90 + run % 10  # the keystore's grants cover 90-99
            run += 1
            label = f"{'secure' if secure else 'plain'}_{rnd}"
            print(f"[security] round {rnd + 1}: {'SROS2' if secure else 'no security'}", flush=True)
            s = run_one(secure, keystore, int(a.seconds * 20), domain, logdir, label)
            print(f"  {s}", flush=True)
            pooled.setdefault(secure, []).append(s)
    rows = []
    med = statistics.median
    for secure, runs in pooled.items():
        rows.append(dict(security=secure, runs=len(runs), median_us=med([r["median"] for r in runs]),
                         p99_us=max(r["p99"] for r in runs), max_us=max(r["max"] for r in runs),
                         n=sum(r["n"] for r in runs), lost=sum(r["lost"] for r in runs),
                         cpu_percent=med([r["cpu_percent"] for r in runs]), rss_mb=med([r["rss_mb"] for r in runs])))
    bl.write_json(a.out, dict(machine=bl.machine(), rows=rows, runs={str(k): v for k, v in pooled.items()}))
    print()
    print("| security | median (us) | p99, worst round (us) | max (us) | n | lost | CPU (% of one core) | RSS (MB) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in sorted(rows, key=lambda r: r["security"]):
        print(f"| {'SROS2 (Enforce)' if r['security'] else 'off'} | {r['median_us']:.0f} | {r['p99_us']:.0f} "
              f"| {r['max_us']:.0f} | {r['n']} | {r['lost']} | {r['cpu_percent']:.2f} | {r['rss_mb']:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
