#!/usr/bin/env python3
"""A Zenoh router for the nodes' Zenoh backend (RMW_IMPLEMENTATION=rmw_zenoh_cpp),
the counterpart of rmw_zenoh's `ros2 run rmw_zenoh_cpp rmw_zenohd` for a
machine without ROS: Zenoh's own router (the `eclipse-zenoh` package from
PyPI: `pip install eclipse-zenoh==1.10.2`), configured as rmw_zenohd
configures it. This script only configures and opens it.

    python3 launch_scripts/zenoh_router.py                  # tcp/localhost:7447
    python3 launch_scripts/zenoh_router.py --listen tcp/0.0.0.0:7447

ZENOH_ROUTER_CONFIG_URI (a JSON5 router config, as rmw_zenohd reads it) replaces
the defaults below; ZENOH_CONFIG_OVERRIDE (`key=value;...`) applies on top.
`zenohd` (`cargo install zenohd --version 1.10.2`) is the same router as a
binary: `zenohd --no-multicast-scouting -l tcp/localhost:7447`.
Prints `READY <router id>` once it listens; stops on SIGINT or SIGTERM.
"""

import argparse
import os
import signal
import sys
import threading

import zenoh

# rmw_zenoh's DEFAULT_RMW_ZENOH_ROUTER_CONFIG.json5, the keys that matter:
# a router, no multicast scouting, gossip to tell peers of each other.
ROUTER_DEFAULTS = """{
  mode: "router",
  scouting: {
    multicast: { enabled: false },
    gossip: { enabled: true, multihop: false, autoconnect: { router: [], peer: ["router", "peer"] } },
  },
  timestamping: { enabled: { router: true, peer: true, client: false } },
  routing: { router: { peers_failover_brokering: true } },
}"""


def config(listen):
    uri = os.environ.get("ZENOH_ROUTER_CONFIG_URI", "").strip()
    conf = zenoh.Config.from_file(uri) if uri else zenoh.Config.from_json5(ROUTER_DEFAULTS)
    if not uri:
        conf.insert_json5("listen/endpoints", f'["{listen}"]')
    for entry in filter(None, (e.strip() for e in os.environ.get("ZENOH_CONFIG_OVERRIDE", "").split(";"))):
        key, sep, value = entry.partition("=")
        if not sep:
            sys.exit(f"ZENOH_CONFIG_OVERRIDE entry {entry!r} is not key=value")
        conf.insert_json5(key.strip(), value.strip())
    return conf


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--listen", default="tcp/localhost:7447", help="endpoint to listen on (default %(default)s)")
    a = ap.parse_args()
    stop = threading.Event()
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda *_: stop.set())
    with zenoh.open(config(a.listen)) as session:
        print(f"READY {session.zid()}", flush=True)
        stop.wait()


if __name__ == "__main__":
    main()
