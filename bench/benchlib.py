"""Shared helpers of the DDS benchmarks (bench/latency.py, footprint.py,
fleet.py): environments for the Rust nodes and the rclpy venvs, process
start/stop (only the processes started here, by their handle), /proc
sampling, percentiles, and the check that we run inside a private network
namespace."""

import json
import math
import os
import platform
import signal
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
# ADAPTIVE_LOS_BENCH_BIN_DIR: another build's release directory, to compare
# two builds in one run (BENCHMARKS.md, "The DDS hop").
RELEASE = os.environ.get("ADAPTIVE_LOS_BENCH_BIN_DIR") or os.path.join(ROOT, "target", "release")
GUIDANCE_NODE = os.path.join(RELEASE, "guidance_node")
VESSEL_SIM_NODE = os.path.join(RELEASE, "vessel_sim_node")
RELAY_RS = os.path.join(RELEASE, "examples", "relay")
FLEET_OBSERVER = os.path.join(RELEASE, "examples", "fleet_observer")
# The shipped parameters: the Section VI path (the probes' vessel moves on
# it) and end_of_path continue. A bare guidance_node has no path and waits
# for one, publishing no reference (the "safe and honest" issue).
GUIDANCE_PARAMS = ["--params-file", os.path.join(ROOT, "msg_config", "guidance_node.yaml")]
CLK_TCK = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")


def require_private_net():
    if os.environ.get("PRIVATE_NET_INSIDE") != "1":
        sys.exit(f"{sys.argv[0]}: speaks DDS; run it through its .sh wrapper, which creates a "
                 "private network namespace")
    with open("/proc/net/dev") as f:  # per network namespace, unlike /sys/class/net
        links = [line.split(":")[0].strip() for line in f.readlines()[2:]]
    if links != ["lo"]:
        sys.exit(f"{sys.argv[0]}: interfaces other than lo exist ({links}): refusing to run DDS")


def venv_python(distro):
    return os.path.join(ROOT, ".venv", distro, "bin", "python")


def env(domain_id, distro=None):
    """Environment of a node: localhost discovery, the given domain; for an
    rclpy process Fast DDS, and no leftover bootstrap marker of another venv."""
    e = dict(os.environ)
    e["ROS_DOMAIN_ID"] = str(domain_id)
    e["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    e.pop("ROS_LOCALHOST_ONLY", None)
    e.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    e["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    e.setdefault("RUST_LOG", "warn,rustdds=error,ros2_client=error")
    if distro:
        e["ROS_DISTRO"] = distro
    return e


class Proc:
    """A child process with its output in a log file."""

    def __init__(self, argv, env, log_path):
        self.argv = argv
        self.log_path = log_path
        self.log = open(log_path, "w")
        self.p = subprocess.Popen(argv, env=env, stdout=self.log, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL)
        self.pid = self.p.pid

    def alive(self):
        return self.p.poll() is None

    def stop(self, timeout=5.0):
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGTERM)
            try:
                self.p.wait(timeout)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait()
        self.log.close()
        return self.p.returncode

    def wait_ready(self, pattern="READY", timeout=30.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with open(self.log_path) as f:
                if pattern in f.read():
                    return True
            if not self.alive():
                return False
            time.sleep(0.05)
        return False


def cpu_ticks(pid):
    """utime + stime of a process (all its threads), clock ticks."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


def memory_kb(pid):
    """(VmRSS, VmHWM) in kB."""
    rss = hwm = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
            elif line.startswith("VmHWM:"):
                hwm = int(line.split()[1])
    return rss, hwm


def udp_counters():
    """UDP counters of this network namespace (/proc/net/snmp): datagrams in
    and out, and those dropped for a full receive buffer (RcvbufErrors)."""
    with open("/proc/net/snmp") as f:
        rows = [line.split() for line in f if line.startswith("Udp:")]
    return dict(zip(rows[0][1:], map(int, rows[1][1:])))


def udp_delta(before, after):
    keys = ("InDatagrams", "OutDatagrams", "RcvbufErrors", "SndbufErrors", "InErrors")
    return {k: after.get(k, 0) - before.get(k, 0) for k in keys}


def udp_socket_drops(pids):
    """{pid: dropped datagrams} over the UDP sockets each process holds
    (/proc/net/udp 'drops' column, this namespace; includes multicast
    sockets)."""
    drops_by_inode = {}
    for path in ("/proc/net/udp", "/proc/net/udp6"):
        try:
            with open(path) as f:
                for line in f.readlines()[1:]:
                    parts = line.split()
                    drops_by_inode[parts[9]] = int(parts[-1])
        except FileNotFoundError:
            pass
    out = {}
    for pid in pids:
        total = 0
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                try:
                    link = os.readlink(f"/proc/{pid}/fd/{fd}")
                except OSError:
                    continue
                if link.startswith("socket:["):
                    total += drops_by_inode.get(link[8:-1], 0)
        except FileNotFoundError:
            continue
        out[pid] = total
    return out


def percentile(xs, q):
    """Nearest-rank percentile of a sorted list, q in [0, 100]."""
    if not xs:
        return float("nan")
    k = max(0, min(len(xs) - 1, math.ceil(q / 100.0 * len(xs)) - 1))
    return xs[k]


def stats(xs):
    xs = sorted(xs)
    if not xs:
        return dict(n=0)
    return dict(n=len(xs), median=percentile(xs, 50), p90=percentile(xs, 90), p99=percentile(xs, 99),
                max=xs[-1], min=xs[0], mean=sum(xs) / len(xs))


def machine():
    model = ""
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    with open("/proc/loadavg") as f:
        load = f.read().split()[:3]
    return dict(nproc=os.cpu_count(), cpu=model, kernel=platform.release(),
                python=platform.python_version(), loadavg_at_start=" ".join(load),
                date=time.strftime("%Y-%m-%d %H:%M:%S"))


def write_json(path, doc):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
