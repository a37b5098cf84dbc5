#!/usr/bin/env python3
"""Footprint: resident memory and CPU share of the guidance node and the
simulated vessel over a 60 s window at 50 Hz input, next to the rclpy
anchor doing the same work. Run through ``bench/footprint.sh`` (private
network namespace).

Pairs, one after the other, each in its own ROS domain:

* ``rust``: ``vessel_sim_node -p rate_hz:=50.0`` + ``guidance_node``
* ``rclpy_<distro>``: ``vessel_sim_node -p rate_hz:=50.0`` +
  ``bench/rclpy_anchor.py`` under that venv

For each: start both, let them run ``--warmup`` s (discovery, first
steps), then over ``--window`` s read ``/proc/PID/stat`` (utime + stime of
all threads) at both ends, and ``/proc/PID/status`` (VmRSS, VmHWM) every
second. ``bench/monitor.py`` listens to ``/diagnostics`` to confirm the
guidance side really stepped at 50 Hz (its ``steps`` count over the window).
CPU share = CPU seconds / wall seconds, in % of one core.
"""

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def measure(kind, distro, domain, a, logdir, extra_env=None):
    e = bl.env(domain, distro)
    e.update(extra_env or {})
    mon_out = os.path.join(logdir, f"monitor_{kind}.json")
    mon = bl.Proc([bl.venv_python(distro), os.path.join(HERE, "monitor.py"), "--out", mon_out],
                  e, os.path.join(logdir, f"monitor_{kind}.log"))
    mon.wait_ready()
    ros = ["--ros-args", "-r", "__ns:=/vessel"]
    if kind.startswith("rust"):
        g_argv = [bl.GUIDANCE_NODE] + ros + bl.GUIDANCE_PARAMS
    else:
        g_argv = [bl.venv_python(distro), os.path.join(HERE, "rclpy_anchor.py")] + ros
    guidance = bl.Proc(g_argv, e, os.path.join(logdir, f"guidance_{kind}.log"))
    sim = bl.Proc([bl.VESSEL_SIM_NODE] + ros + ["-p", f"rate_hz:={a.rate:.1f}"], e,
                  os.path.join(logdir, f"sim_{kind}.log"))
    procs = dict(guidance=guidance, sim=sim)
    try:
        time.sleep(a.warmup)
        for name, p in procs.items():
            if not p.alive():
                raise RuntimeError(f"{name} died, see {p.log_path}")
        t0 = time.monotonic()
        ticks0 = {n: bl.cpu_ticks(p.pid) for n, p in procs.items()}
        rss = {n: [] for n in procs}
        while time.monotonic() - t0 < a.window:
            for n, p in procs.items():
                rss[n].append(bl.memory_kb(p.pid)[0])
            time.sleep(1.0)
        t1 = time.monotonic()
        ticks1 = {n: bl.cpu_ticks(p.pid) for n, p in procs.items()}
        hwm = {n: bl.memory_kb(p.pid)[1] for n, p in procs.items()}
    finally:
        mon.stop()
        for p in procs.values():
            p.stop()
    with open(mon_out) as f:
        diag = json.load(f)["diagnostics"]
    inside = [d for d in diag if t0 <= d["t"] <= t1 and "steps" in d["values"]]
    rate = None
    if len(inside) >= 2:
        first, last = inside[0], inside[-1]
        rate = (int(last["values"]["steps"]) - int(first["values"]["steps"])) / (last["t"] - first["t"])
    wall = t1 - t0
    out = {}
    for n in procs:
        cpu_s = (ticks1[n] - ticks0[n]) / bl.CLK_TCK
        out[n] = dict(cpu_percent_of_one_core=100.0 * cpu_s / wall, cpu_s=cpu_s,
                      rss_kb_median=statistics.median(rss[n]), rss_kb_max=max(rss[n]),
                      rss_kb_min=min(rss[n]), vm_hwm_kb=hwm[n], rss_kb_first=rss[n][0], rss_kb_last=rss[n][-1],
                      rss_series_kb=rss[n])
    out["window_s"] = wall
    out["guidance_step_rate_hz"] = rate
    out["argv"] = dict(guidance=g_argv, sim=sim.argv)
    return out


def main():
    ap = argparse.ArgumentParser(description="memory and CPU of the nodes at 50 Hz")
    ap.add_argument("--distros", default="jazzy kilted", help="rclpy anchors to run")
    ap.add_argument("--rate", type=float, default=50.0)
    ap.add_argument("--window", type=float, default=60.0)
    ap.add_argument("--warmup", type=float, default=8.0)
    ap.add_argument("--arena-max", type=int, default=16,
                    help="also run the Rust pair with MALLOC_ARENA_MAX=N (glibc malloc arenas; the nodes "
                         "use 1 unless it is set; 16 = glibc's default of 8 per core here); 0: skip")
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "target", "bench", "footprint.json"))
    a = ap.parse_args()
    bl.require_private_net()
    logdir = os.path.join(bl.ROOT, "target", "bench", "footprint_logs")
    os.makedirs(logdir, exist_ok=True)
    doc = dict(machine=bl.machine(), rate_hz=a.rate, results={})
    distros = [d for d in a.distros.split() if os.path.exists(bl.venv_python(d))]
    monitor_distro = distros[0] if distros else None
    if monitor_distro is None:
        sys.exit("footprint: needs an rclpy venv (.venv/jazzy or .venv/kilted) for the monitor")
    runs = [("rust", monitor_distro, {})]
    if a.arena_max:
        runs.append((f"rust_arena{a.arena_max}", monitor_distro, {"MALLOC_ARENA_MAX": str(a.arena_max)}))
    runs += [(f"rclpy_{d}", d, {}) for d in distros]
    for i, (kind, distro, extra) in enumerate(runs):
        print(f"[footprint] {kind}: {a.warmup:.0f} s warm-up + {a.window:.0f} s window at {a.rate:.0f} Hz "
              f"{extra or ''}", flush=True)
        doc["results"][kind] = measure(kind, distro, 40 + i, a, logdir, extra)
        doc["results"][kind]["env"] = extra
    with open("/proc/loadavg") as f:
        doc["machine"]["loadavg_at_end"] = f.read().split()[:3]
    bl.write_json(a.out, doc)
    print()
    print("| guidance | process | CPU (% of one core) | RSS median (MB) | RSS max (MB) | VmHWM (MB) | steps/s |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for kind, r in doc["results"].items():
        for n in ("guidance", "sim"):
            p = r[n]
            label = {"guidance": "guidance_node" if kind.startswith("rust") else "rclpy_anchor.py",
                     "sim": "vessel_sim_node"}[n]
            rate = f"{r['guidance_step_rate_hz']:.1f}" if n == "guidance" and r["guidance_step_rate_hz"] else ""
            print(f"| {kind} | {label} | {p['cpu_percent_of_one_core']:.2f} | {p['rss_kb_median'] / 1024:.1f} "
                  f"| {p['rss_kb_max'] / 1024:.1f} | {p['vm_hwm_kb'] / 1024:.1f} | {rate} |")
    print()
    for kind in [k for k in doc["results"] if k.startswith("rust")]:
        r = doc["results"][kind]["guidance"]
        print(f"{kind} guidance_node: RSS {r['rss_kb_max'] / 1024:.1f} MB (target < 15: "
              f"{'met' if r['rss_kb_max'] < 15 * 1024 else 'MISSED'}), CPU {r['cpu_percent_of_one_core']:.2f} % "
              f"(target < 2: {'met' if r['cpu_percent_of_one_core'] < 2 else 'MISSED'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
