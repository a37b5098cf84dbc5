#!/usr/bin/env python3
"""Fleet scale: N vessel + guidance pairs (``launch_scripts/fleet.sh N``)
on one DDS domain, N = 1, 5, 20 by default. Run through
``bench/fleet.sh`` (private network namespace).

For each N, in a fresh domain:

1. ``bench/monitor.py`` (rclpy) starts and subscribes ``/diagnostics`` and
   every pair's ``guidance/heading_ref``; once it is READY, t0 is taken and
   ``fleet.sh N`` started.
2. Time to first reference of pair k = arrival at the monitor of its first
   ``heading_ref`` - t0 (so it includes process start, DDS discovery
   between all 2N + 1 participants, the sim's wait for its guidance and the
   monitor's own matching). Reported: the slowest pair (= time until every
   pair publishes) and the median.
3. Every second: VmRSS of all 2N processes (sum); CPU = utime + stime of
   all of them over the steady window [t0 + settle, end].
4. Rate: each guidance node's ``step_rate_hz`` in its 1 Hz diagnostics over
   the steady window; a pair "misses its rate" when any report is below
   95 % of the sim rate (20 Hz), or a report is missing for more than 2.5 s.
5. Convergence at the end (``--seconds`` after t0, default 120 s; the
   slowest Section VI direction converges to 1 % in ~80 s): the last
   diagnostics' current estimate against the pair's truth: speed within 2 %
   and direction within 2 degrees.
"""

import argparse
import json
import math
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
FLEET = os.path.join(bl.ROOT, "launch_scripts", "fleet.sh")


def read_pidfile(path):
    pairs, up = {}, False
    try:
        with open(path) as f:
            for line in f:
                parts = line.split()
                if parts == ["up"]:
                    up = True
                elif len(parts) == 4:
                    k, role, pid, d = parts
                    pairs.setdefault(int(k), {})[role] = int(pid)
                    pairs[int(k)]["direction_deg"] = float(d)
    except FileNotFoundError:
        pass
    return pairs, up


def run_fleet(n, domain, a, logdir, distro, layout="process"):
    e = bl.env(domain, distro)
    router = None
    if a.rmw == "zenoh":
        # One router for the whole fleet, as rmw_zenoh deployments run one
        # per host; the nodes find each other through its gossip.
        endpoint = f"tcp/127.0.0.1:{17300 + domain}"
        router = bl.Proc([bl.venv_python("kilted"), os.path.join(bl.ROOT, "launch_scripts", "zenoh_router.py"),
                          "--listen", endpoint], e, os.path.join(logdir, f"router_{n}.log"))
        if not router.wait_ready(timeout=15):
            raise RuntimeError("zenoh router did not start")
        e = dict(e, RMW_IMPLEMENTATION="rmw_zenoh_cpp", ZENOH_CONFIG_OVERRIDE=f'connect/endpoints=["{endpoint}"]')
    namespaces = [f"/vessel_{k}" for k in range(1, n + 1)]
    mon_out = os.path.join(logdir, f"monitor_{n}.json")
    me = dict(e)
    if a.observer == "rust" or router:
        mon = bl.Proc([bl.FLEET_OBSERVER, "--count", str(n), "--prefix", "/vessel_", "--out", mon_out],
                      me, os.path.join(logdir, f"monitor_{n}.log"))
    else:
        if a.monitor_range:
            me["ROS_AUTOMATIC_DISCOVERY_RANGE"] = a.monitor_range
        if a.monitor_profile:
            me["FASTDDS_DEFAULT_PROFILES_FILE"] = me["FASTRTPS_DEFAULT_PROFILES_FILE"] = a.monitor_profile
        mon = bl.Proc([bl.venv_python(distro), os.path.join(HERE, "monitor.py"), "--out", mon_out,
                       "--namespaces", " ".join(namespaces)], me, os.path.join(logdir, f"monitor_{n}.log"))
    if not mon.wait_ready(timeout=30):
        raise RuntimeError("monitor did not start")
    pidfile = os.path.join(logdir, f"pids_{layout}_{n}.txt")
    fe = dict(e, FLEET_NO_BUILD="1", FLEET_PID_FILE=pidfile, FLEET_RATE_HZ=str(a.rate),
              FLEET_LOG_DIR=os.path.join(logdir, f"fleet_{layout}_{n}"))
    udp0 = bl.udp_counters()
    t0 = time.monotonic()
    t0_wall = time.time()
    fleet_argv = [FLEET] + (["--container"] if layout == "container" else []) + [str(n)]
    fleet = bl.Proc(fleet_argv, fe, os.path.join(logdir, f"fleet_{layout}_{n}.log"))
    pairs, up = {}, False
    while not up and time.monotonic() - t0 < 30:
        time.sleep(0.05)
        pairs, up = read_pidfile(pidfile)
    if not up:
        fleet.stop()
        mon.stop()
        raise RuntimeError("fleet.sh did not start")
    # Containers: every pair names the same two processes.
    pids = sorted({p[r] for p in pairs.values() for r in ("sim", "guidance")})
    router_ticks0 = None
    rss_total, ticks_start, t_ticks = [], None, None
    settle = a.settle
    try:
        while time.monotonic() - t0 < a.seconds:
            now = time.monotonic()
            if ticks_start is None and now - t0 >= settle:
                ticks_start = sum(bl.cpu_ticks(p) for p in pids)
                router_ticks0 = bl.cpu_ticks(router.pid) if router else None
                t_ticks = now
            rss_total.append(sum(bl.memory_kb(p)[0] for p in pids))
            time.sleep(1.0)
        t_end = time.monotonic()
        ticks_end = sum(bl.cpu_ticks(p) for p in pids)
        hwm_total = sum(bl.memory_kb(p)[1] for p in pids)
        # Per node: a container's RSS shared out among its n nodes.
        share = n if layout == "container" else 1
        per_proc_rss = {r: [bl.memory_kb(p[r])[0] / share for p in pairs.values()] for r in ("sim", "guidance")}
        all_alive = all(os.path.exists(f"/proc/{p}") for p in pids)
        udp = bl.udp_delta(udp0, bl.udp_counters())
        drops = bl.udp_socket_drops(pids + [mon.pid])
        udp["drops_monitor"] = drops.get(mon.pid, 0)
        udp["drops_sims"] = sum(drops.get(p, 0) for p in {p["sim"] for p in pairs.values()})
        udp["drops_guidance"] = sum(drops.get(p, 0) for p in {p["guidance"] for p in pairs.values()})
        router_res = None
        if router:
            router_res = dict(cpu_percent_of_one_core=100 * (bl.cpu_ticks(router.pid) - router_ticks0) / bl.CLK_TCK
                              / (t_end - t_ticks), rss_mb=bl.memory_kb(router.pid)[0] / 1024)
    finally:
        mon.stop()
        fleet.stop(timeout=15)
        if router:
            router.stop()
    with open(mon_out) as f:
        m = json.load(f)
    if m.get("clock") == "unix":  # the Rust observer: wall-clock times, map them onto ours
        shift = t0 - t0_wall
        m["first_reference"] = {k: v + shift for k, v in m["first_reference"].items()}
        for d in m["diagnostics"]:
            d["t"] += shift
    first = {ns: t - t0 for ns, t in m["first_reference"].items()}
    by_ns = {}
    for d in m["diagnostics"]:
        # name: "/vessel_k/los_guidance: adaptive LOS guidance"
        ns = d["name"].split(":")[0].rsplit("/", 1)[0]
        by_ns.setdefault(ns, []).append(d)
    pair_res = {}
    for k, p in sorted(pairs.items()):
        ns = f"/vessel_{k}"
        ds = [d for d in by_ns.get(ns, []) if "steps" in d["values"]]
        # First reference: seen by the monitor on heading_ref.
        # Unseen: the arrival of the first diagnostics that counted a step
        # bounds it from above.
        est = next((d["t"] - t0 for d in ds if int(d["values"]["steps"]) > 0), None)
        seen = first.get(ns)
        # Rate over 5 s windows of the steps counter, in the steady window.
        steady = [d for d in ds if d["t"] >= t_ticks]
        rates = []
        j = 0
        for i, d in enumerate(steady):
            while j < len(steady) and steady[j]["t"] < d["t"] + 5.0:
                j += 1
            if j < len(steady):
                e_ = steady[j]
                rates.append((int(e_["values"]["steps"]) - int(d["values"]["steps"])) / (e_["t"] - d["t"]))
        gaps = [b["t"] - a_["t"] for a_, b in zip(steady, steady[1:])]
        last = next((d for d in reversed(ds) if "current_speed_m_s" in d["values"]), None)
        truth_dir = math.radians(p["direction_deg"])
        conv = None
        if last:
            sp = float(last["values"]["current_speed_m_s"])
            di = float(last["values"]["current_direction_rad"])
            ddeg = math.degrees(math.atan2(math.sin(di - truth_dir), math.cos(di - truth_dir)))
            conv = dict(speed=sp, direction_deg=math.degrees(di),
                        speed_err_pct=100 * abs(sp - a.current_speed) / a.current_speed,
                        direction_err_deg=ddeg, flag=last["values"].get("converged"), at_s=last["t"] - t0)
            conv["ok"] = conv["speed_err_pct"] <= 2.0 and abs(ddeg) <= 2.0
        observed = bool(steady)
        pair_res[ns] = dict(
            truth_direction_deg=p["direction_deg"], observed=observed,
            first_reference_s=seen if seen is None else seen - 0.0, first_reference_bound_s=est,
            first_reference_best_s=seen if seen is not None else est,
            rate_min_hz=min(rates) if rates else None,
            rate_median_hz=statistics.median(rates) if rates else None,
            reports=len(steady), max_report_gap_s=max(gaps) if gaps else None,
            missed_rate=observed and ((not rates) or min(rates) < 0.95 * a.rate or max(gaps, default=0) > 2.5),
            converged=conv)
    firsts = [v["first_reference_best_s"] for v in pair_res.values()]
    known = [f for f in firsts if f is not None]
    cpu_s = (ticks_end - ticks_start) / bl.CLK_TCK
    return dict(
        n=n, rmw=a.rmw, layout=layout, processes=len(pids), router=router_res, seconds=a.seconds, settle_s=settle, rate_hz=a.rate,
        all_first_reference_s=max(firsts) if known and len(known) == len(firsts) else None,
        slowest_observed_first_reference_s=max(known) if known else None,
        median_first_reference_s=statistics.median(known) if known else None,
        pairs_first_reference_seen=sum(v["first_reference_s"] is not None for v in pair_res.values()),
        pairs_without_reference=sum(f is None for f in firsts),
        pairs_observed=sum(v["observed"] for v in pair_res.values()),
        cpu_percent_of_one_core=100 * cpu_s / (t_end - t_ticks),
        rss_total_mb_max=max(rss_total) / 1024, rss_total_mb_end=rss_total[-1] / 1024,
        hwm_total_mb=hwm_total / 1024,
        rss_guidance_mb_median=statistics.median(per_proc_rss["guidance"]) / 1024,
        rss_sim_mb_median=statistics.median(per_proc_rss["sim"]) / 1024,
        pairs_missing_rate=sum(bool(v["missed_rate"]) for v in pair_res.values()),
        pairs_converged=sum(bool(v["converged"] and v["converged"]["ok"]) for v in pair_res.values()),
        all_alive=all_alive, udp=udp, pairs=pair_res)


def main():
    ap = argparse.ArgumentParser(description="N vessel + guidance pairs on one DDS domain")
    ap.add_argument("--sizes", default="1 5 20")
    ap.add_argument("--layouts", default="process",
                    help="'process' (a process per node), 'container' (launch_scripts/fleet.sh --container: "
                         "one guidance_node --fleet and one vessel_sim_node --fleet), or both, run in turn per N")
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--settle", type=float, default=15.0, help="CPU and rate window starts this long after t0")
    ap.add_argument("--rate", type=float, default=20.0)
    ap.add_argument("--current-speed", type=float, default=1.0)
    ap.add_argument("--distro", default="jazzy", help="venv of the rclpy monitor")
    ap.add_argument("--rmw", choices=["dds", "zenoh"], default="dds",
                    help="zenoh: RMW_IMPLEMENTATION=rmw_zenoh_cpp for every node, one router "
                         "(launch_scripts/zenoh_router.py, Kilted venv); the observer is the Rust one")
    ap.add_argument("--observer", choices=["rust", "rclpy"], default="rust",
                    help="rust: examples/fleet_observer (ros2-client); rclpy: bench/monitor.py")
    ap.add_argument("--monitor-profile", default=os.path.join(HERE, "fastdds_monitor.xml"),
                    help="Fast DDS XML profile of the observer (4 MB socket buffers); '' for none")
    ap.add_argument("--monitor-range", default="SUBNET",
                    help="ROS_AUTOMATIC_DISCOVERY_RANGE of the observer (the namespace has only lo, so SUBNET "
                         "stays on this machine; Fast DDS in LOCALHOST mode does not listen to multicast "
                         "discovery); '' keeps LOCALHOST")
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "target", "bench", "fleet.json"))
    a = ap.parse_args()
    bl.require_private_net()
    logdir = os.path.join(bl.ROOT, "target", "bench", "fleet_logs")
    os.makedirs(logdir, exist_ok=True)
    doc = dict(machine=bl.machine(), results=[])
    runs = [(n, layout) for n in map(int, a.sizes.split()) for layout in a.layouts.split()]
    for i, (n, layout) in enumerate(runs):
        print(f"[fleet] N = {n}, {layout}: {a.seconds:.0f} s", flush=True)
        r = run_fleet(n, 60 + i + (20 if a.rmw == "zenoh" else 0), a, logdir, a.distro, layout)
        doc["results"].append(r)
        print(f"  first reference: slowest {r['slowest_observed_first_reference_s']} s, median "
              f"{r['median_first_reference_s']} s ({r['pairs_first_reference_seen']} seen, "
              f"{r['pairs_without_reference']} unknown); observed {r['pairs_observed']}/{n}; "
              f"CPU {r['cpu_percent_of_one_core']:.1f} % of one core; RSS {r['rss_total_mb_max']:.0f} MB; "
              f"missed rate {r['pairs_missing_rate']}; converged {r['pairs_converged']}/{n}; udp {r['udp']}; "
              f"router {r['router']}",
              flush=True)
        bl.write_json(a.out, doc)
    with open("/proc/loadavg") as f:
        doc["machine"]["loadavg_at_end"] = f.read().split()[:3]
    bl.write_json(a.out, doc)
    print()
    print(f"{a.rmw}:")
    print("| layout | N | first reference, slowest / median (s) | pairs observed | CPU (% of one core) | RSS total (MB) "
          "| per guidance / sim (MB) | pairs missing rate | converged | UDP rcvbuf drops |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in doc["results"]:
        sf, mf = r["slowest_observed_first_reference_s"], r["median_first_reference_s"]
        print(f"| {r['layout']} | {r['n']} | {sf if sf is None else f'{sf:.2f}'} / {mf if mf is None else f'{mf:.2f}'} "
              f"| {r['pairs_observed']}/{r['n']} | {r['cpu_percent_of_one_core']:.1f} | {r['rss_total_mb_max']:.0f} "
              f"| {r['rss_guidance_mb_median']:.1f} / {r['rss_sim_mb_median']:.1f} | {r['pairs_missing_rate']} "
              f"| {r['pairs_converged']}/{r['n']} | {r['udp']['RcvbufErrors']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
