#!/usr/bin/env python3
"""End-to-end latency through DDS, four targets in the same harness and the
same run, plus the UDP loopback floor. Run through ``bench/latency.sh``
(which builds and enters a private network namespace).

For each ROS distribution (venv), input rate and target: start the target,
run ``bench/latency_probe.py`` under that venv (rclpy publisher and
subscriber in one process), stop the target. Targets:

* ``guidance_node``  target/release/guidance_node (the product)
* ``relay_rs``       target/release/examples/relay (bare ros2-client relay)
* ``rclpy_anchor``   bench/rclpy_anchor.py (same law in rclpy)
* ``rclpy_relay``    bench/rclpy_relay.py (bare rclpy relay)
* ``udp_floor``      bench/udp_echo.py, plain UDP ping-pong on 127.0.0.1
* ``guidance_node+hr``, ``rclpy_anchor+hr``: the two nodes again, the probe
  timing ``guidance/heading_ref`` instead of ``tracking_error`` (round 0 only)

Every run gets its own ROS_DOMAIN_ID. Results: target/bench/latency.json
and a Markdown table on stdout.
"""

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
TARGETS = ["guidance_node", "relay_rs", "rclpy_anchor", "rclpy_relay"]
# The nodes again, with the probe also timing heading_ref (a separate run, so
# the extra subscription does not touch the four-target comparison).
HR_TARGETS = ["guidance_node+hr", "rclpy_anchor+hr"]


def target_argv(name, distro):
    name = name.removesuffix("+hr")
    ros = ["--ros-args", "-r", "__ns:=/vessel"]
    if name == "guidance_node":
        return [bl.GUIDANCE_NODE] + ros + bl.GUIDANCE_PARAMS
    if name == "relay_rs":
        return [bl.RELAY_RS] + ros
    py = bl.venv_python(distro)
    if name == "rclpy_anchor":
        return [py, os.path.join(HERE, "rclpy_anchor.py")] + ros
    if name == "rclpy_relay":
        return [py, os.path.join(HERE, "rclpy_relay.py")] + ros
    raise ValueError(name)


def probe(distro, domain, rate, count, warmup, out, logdir, label, mode="dds", extra=()):
    argv = [bl.venv_python(distro), os.path.join(HERE, "latency_probe.py"), "--mode", mode,
            "--rate", str(rate), "--count", str(count), "--warmup", str(warmup), "--out", out, *extra]
    p = bl.Proc(argv, bl.env(domain, distro), os.path.join(logdir, f"probe_{label}.log"))
    rc = p.p.wait()
    p.log.close()
    if rc != 0:
        print(f"  probe {label} failed (rc {rc}), see {p.log_path}", file=sys.stderr)
        return None
    with open(out) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description="end-to-end DDS latency")
    ap.add_argument("--distros", default="jazzy kilted")
    ap.add_argument("--rates", default="20 200")
    ap.add_argument("--targets", default=" ".join(TARGETS + HR_TARGETS))
    ap.add_argument("--seconds", type=float, default=30.0,
                    help="measured seconds per run at 20 Hz (half of it at 200 Hz, at least 600 samples)")
    ap.add_argument("--rounds", type=int, default=1, help="repeat the target sequence, pooling samples")
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "target", "bench", "latency.json"))
    a = ap.parse_args()
    bl.require_private_net()
    logdir = os.path.join(bl.ROOT, "target", "bench", "latency_logs")
    os.makedirs(logdir, exist_ok=True)
    doc = dict(machine=bl.machine(), results={})
    domain = 10
    for distro in a.distros.split():
        if not os.path.exists(bl.venv_python(distro)):
            print(f"no .venv/{distro}: skipped (tests/run_all.sh creates it)", file=sys.stderr)
            continue
        for rate in map(int, a.rates.split()):
            secs = a.seconds if rate <= 20 else a.seconds / 2
            count = max(600, int(secs * rate))
            warmup = max(20, rate)  # one second
            samples = {}
            for rnd in range(a.rounds):
                order = a.targets.split()
                if rnd % 2:
                    order = order[::-1]
                for t in order:
                    if t.endswith("+hr") and rnd > 0:
                        continue
                    domain += 1
                    label = f"{distro}_{rate}hz_{t}_r{rnd}"
                    print(f"[latency] {label}: {count} samples at {rate} Hz (domain {domain})", flush=True)
                    proc = bl.Proc(target_argv(t, distro), bl.env(domain, distro),
                                   os.path.join(logdir, f"target_{label}.log"))
                    try:
                        res = probe(distro, domain, rate, count, warmup,
                                    os.path.join(logdir, f"{label}.json"), logdir, label,
                                    extra=("--with-heading-ref",) if t.endswith("+hr") else ())
                    finally:
                        proc.stop()
                    if res and "latency_us" in res:
                        s = samples.setdefault(t, dict(latency_us=[], lost=0, unmatched=0, heading_ref_us=[]))
                        s["latency_us"] += res["latency_us"]
                        s["heading_ref_us"] += res.get("heading_ref_us", [])
                        s["lost"] += res["lost"]
                        s["unmatched"] += res["unmatched"]
                # UDP floor, same rate and count.
                label = f"{distro}_{rate}hz_udp_r{rnd}"
                port = 47000 + domain
                echo = bl.Proc([bl.venv_python(distro), os.path.join(HERE, "udp_echo.py"), str(port)],
                               bl.env(domain, distro), os.path.join(logdir, f"target_{label}.log"))
                echo.wait_ready()
                try:
                    res = probe(distro, domain, rate, count, warmup, os.path.join(logdir, f"{label}.json"),
                                logdir, label, mode="udp", extra=("--udp-port", str(port)))
                finally:
                    echo.stop()
                if res:
                    s = samples.setdefault("udp_floor", dict(latency_us=[], lost=0, unmatched=0))
                    s["latency_us"] += res["latency_us"]
                    s["lost"] += res["lost"]
            doc["results"].setdefault(distro, {})[str(rate)] = {
                t: dict(bl.stats(s["latency_us"]), lost=s["lost"], unmatched=s["unmatched"],
                        heading_ref=bl.stats(s.get("heading_ref_us", [])))
                for t, s in samples.items()}
    doc["machine"]["loadavg_at_end"] = open("/proc/loadavg").read().split()[:3]
    bl.write_json(a.out, doc)
    report(doc)
    return 0


def report(doc):
    print()
    print("| distro | rate | target | median (us) | p99 (us) | max (us) | n | lost |")
    print("|---|---:|---|---:|---:|---:|---:|---:|")
    for distro, by_rate in doc["results"].items():
        for rate, by_t in by_rate.items():
            for t, s in by_t.items():
                if s.get("n") and not t.endswith("+hr"):
                    print(f"| {distro} | {rate} Hz | {t} | {s['median']:.0f} | {s['p99']:.0f} | {s['max']:.0f} "
                          f"| {s['n']} | {s['lost']} |")
    print()
    print("heading_ref (no stamp; paired by time window; separate runs with --with-heading-ref):")
    print("| distro | rate | target | median (us) | p99 (us) | max (us) | n |")
    print("|---|---:|---|---:|---:|---:|---:|")
    for distro, by_rate in doc["results"].items():
        for rate, by_t in by_rate.items():
            for t, s in by_t.items():
                h = s.get("heading_ref", {})
                if h.get("n") and t.endswith("+hr"):
                    print(f"| {distro} | {rate} Hz | {t} | {h['median']:.0f} | {h['p99']:.0f} | {h['max']:.0f} "
                          f"| {h['n']} |")
    print()
    for distro, by_rate in doc["results"].items():
        for rate, r in by_rate.items():
            g, rr, an = (r.get(k, {}).get("median") for k in ("guidance_node", "relay_rs", "rclpy_anchor"))
            if g and rr and an:
                print(f"{distro} {rate} Hz: guidance_node - relay_rs = {g - rr:+.0f} us "
                      f"(target <= 100: {'met' if g - rr <= 100 else 'MISSED'}); "
                      f"guidance_node / rclpy_anchor = {g / an:.2f} "
                      f"(target <= 0.6: {'met' if g / an <= 0.6 else 'MISSED'})")


if __name__ == "__main__":
    sys.exit(main())
