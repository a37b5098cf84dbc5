#!/usr/bin/env python3
"""DDS against Zenoh, same harness, same run (issue 15): position ->
answer latency and the target's CPU and memory, for `guidance_node` and
the ros2-client relay (`examples/relay.rs`, same plumbing, no law), each
on DDS (RustDDS; the probe is rclpy on Fast DDS) and on Zenoh
(ros2-client's backend through a router; the probe is eclipse-zenoh
speaking rmw_zenoh's protocol, `latency_probe.py --mode zenoh`), plus the
UDP loopback floor. Run through `bench/middleware.sh` (private network
namespace). Rounds alternate the middlewares so drift hits both.

Latency = the probe's arrival of `guidance/tracking_error` minus the
instant before it published `nav/position` (one process, one clock); CPU =
utime + stime of the target over the probe's run after its warm-up, in %
of one core; RSS = the target's VmRSS at the end.
"""

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402
from latency import probe  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROUTER = os.path.join(bl.ROOT, "launch_scripts", "zenoh_router.py")
DISTRO = "kilted"  # the venv with eclipse-zenoh


def summary(lat):
    if not lat:
        return dict(n=0)
    q = statistics.quantiles(lat, n=100)
    return dict(n=len(lat), median=statistics.median(lat), p90=q[89], p99=q[98], max=max(lat))


def run_one(rmw, target, rate, seconds, domain, port, logdir, label):
    e = bl.env(domain, DISTRO)
    router = None
    extra = []
    if rmw == "zenoh":
        endpoint = f"tcp/127.0.0.1:{port}"
        router = bl.Proc([bl.venv_python(DISTRO), ROUTER, "--listen", endpoint], e,
                         os.path.join(logdir, f"router_{label}.log"))
        if not router.wait_ready(timeout=15):
            raise RuntimeError("router did not start")
        e = dict(e, RMW_IMPLEMENTATION="rmw_zenoh_cpp", ZENOH_CONFIG_OVERRIDE=f'connect/endpoints=["{endpoint}"]')
        extra = ["--zenoh-endpoint", endpoint]
    argv = [bl.GUIDANCE_NODE if target == "guidance_node" else bl.RELAY_RS, "--ros-args", "-r", "__ns:=/vessel"]
    if target == "guidance_node":
        argv += bl.GUIDANCE_PARAMS
    proc = bl.Proc(argv, e, os.path.join(logdir, f"{label}.log"))
    count = int(seconds * rate)
    warmup = rate  # one second
    out = os.path.join(logdir, f"probe_{label}.json")
    import threading

    cpu = {}

    def sample_cpu():
        # The window: from the end of the probe's warm-up (match + 0.5 s +
        # 1 s) to its end; the probe's match takes about a second.
        time.sleep(3.0)
        cpu["t0"], cpu["ticks0"] = time.monotonic(), bl.cpu_ticks(proc.pid)
        while proc.alive() and not cpu.get("stop"):
            cpu["t1"], cpu["ticks1"] = time.monotonic(), bl.cpu_ticks(proc.pid)
            time.sleep(0.2)

    th = threading.Thread(target=sample_cpu, daemon=True)
    th.start()
    res = probe(DISTRO, domain, rate, count, warmup, out, logdir, label, mode=rmw, extra=extra)
    cpu["stop"] = True
    th.join()
    rss_kb = bl.memory_kb(proc.pid)[0] if proc.alive() else None
    proc.stop()
    if router:
        router.stop()
    s = summary(res["latency_us"]) if res else dict(n=0)
    if res:
        s["lost"] = res["lost"]
    if "ticks1" in cpu:
        s["cpu_percent"] = 100.0 * (cpu["ticks1"] - cpu["ticks0"]) / bl.CLK_TCK / (cpu["t1"] - cpu["t0"])
    s["rss_mb"] = rss_kb / 1024 if rss_kb else None
    return s


def main():
    ap = argparse.ArgumentParser(description="DDS against Zenoh: latency, CPU, memory")
    ap.add_argument("--rates", default="20 200")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--targets", default="guidance_node relay_rs")
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "target", "bench", "middleware.json"))
    a = ap.parse_args()
    bl.require_private_net()
    logdir = os.path.join(bl.ROOT, "target", "bench", "middleware_logs")
    os.makedirs(logdir, exist_ok=True)
    pooled = {}
    domain = 80
    for rnd in range(a.rounds):
        order = ["dds", "zenoh"] if rnd % 2 == 0 else ["zenoh", "dds"]
        for rate in map(int, a.rates.split()):
            for target in a.targets.split():
                for rmw in order:
                    domain += 1
                    label = f"{rmw}_{target}_{rate}_{rnd}"
                    print(f"[middleware] round {rnd + 1}: {rmw} {target} {rate} Hz", flush=True)
                    s = run_one(rmw, target, rate, a.seconds, domain, 17400 + domain, logdir, label)
                    pooled.setdefault((rmw, target, rate), []).append(s)
                    print(f"  {s}", flush=True)
            # UDP floor, once per rate and round.
            port = 47000 + domain
            echo = bl.Proc([bl.venv_python(DISTRO), os.path.join(HERE, "udp_echo.py"), str(port)],
                           bl.env(domain, DISTRO), os.path.join(logdir, f"udp_{rate}_{rnd}.log"))
            r = probe(DISTRO, domain, rate, int(a.seconds * rate), rate, os.path.join(logdir, "udp.json"),
                      logdir, f"udp_{rate}_{rnd}", mode="udp", extra=["--udp-port", str(port)])
            echo.stop()
            pooled.setdefault(("udp", "floor", rate), []).append(dict(summary(r["latency_us"]), lost=r["lost"]))
    rows = []
    for (rmw, target, rate), runs in pooled.items():
        med = statistics.median
        rows.append(dict(
            rmw=rmw, target=target, rate=rate, runs=len(runs),
            median_us=med([r["median"] for r in runs if r.get("n")]) if any(r.get("n") for r in runs) else None,
            p99_us=max((r["p99"] for r in runs if r.get("n")), default=None),
            max_us=max((r["max"] for r in runs if r.get("n")), default=None),
            n=sum(r.get("n", 0) for r in runs), lost=sum(r.get("lost", 0) for r in runs),
            cpu_percent=med([r["cpu_percent"] for r in runs if "cpu_percent" in r]) if any(
                "cpu_percent" in r for r in runs) else None,
            rss_mb=med([r["rss_mb"] for r in runs if r.get("rss_mb")]) if any(r.get("rss_mb") for r in runs) else None,
        ))
    bl.write_json(a.out, dict(machine=bl.machine(), rows=rows, runs={"|".join(map(str, k)): v for k, v in pooled.items()}))
    print()
    print("| middleware | rate | target | median (us) | p99, worst round (us) | max (us) | n | lost | CPU (% of one core) | RSS (MB) |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    f = lambda v, fmt: "-" if v is None else format(v, fmt)  # noqa: E731
    for r in sorted(rows, key=lambda r: (r["rate"], r["target"], r["rmw"])):
        print(f"| {r['rmw']} | {r['rate']} Hz | {r['target']} | {f(r['median_us'], '.0f')} | {f(r['p99_us'], '.0f')} "
              f"| {f(r['max_us'], '.0f')} | {r['n']} | {r['lost']} | {f(r['cpu_percent'], '.2f')} | {f(r['rss_mb'], '.1f')} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
