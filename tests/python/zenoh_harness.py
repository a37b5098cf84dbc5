"""An independent Zenoh client for the nodes' Zenoh backend: the
`eclipse-zenoh` package, speaking rmw_zenoh's protocol by hand (there is
no rmw_zenoh wheel on PyPI, so no rclpy on Zenoh):

* data keys ``<domain>/<name>/<dds type>/<type hash>``;
* liveliness tokens under ``@ros2_lv/<domain>/...``;
* payloads in CDR (XCDR1, little endian: ``00 01 00 00`` then the fields,
  aligned to their size from the end of that header);
* an attachment on every sample, request and reply: sequence number (i64
  LE), source timestamp (i64 LE, ns), 0x10, the 16-byte source gid.

The type hashes are the ones the Kilted wheels install
(``share/<pkg>/<msg|srv>/<Type>.json``), which a C++ rmw_zenoh node uses.
"""

import json
import os
import struct
import sys
import time
from pathlib import Path

from conftest import REPO, RustNode

ROUTER_SCRIPT = REPO / "launch_scripts" / "zenoh_router.py"


def router_endpoint(port):
    return f"tcp/127.0.0.1:{port}"


def zenoh_env(domain_id, port, **extra):
    """The environment of a node on Zenoh: rmw_zenoh's variables, the router
    on ``port`` (not 7447, so modules cannot meet each other's)."""
    env = dict(os.environ)
    env.update(
        RMW_IMPLEMENTATION="rmw_zenoh_cpp",
        ROS_DOMAIN_ID=str(domain_id),
        ZENOH_CONFIG_OVERRIDE=f'connect/endpoints=["{router_endpoint(port)}"]',
        ZENOH_ROUTER_CHECK_ATTEMPTS="100",
        RUST_LOG=os.environ.get("RUST_LOG", "info"),
    )
    env.update({k: str(v) for k, v in extra.items()})
    return env


def start_router(port):
    return RustNode(
        [sys.executable, str(ROUTER_SCRIPT), "--listen", router_endpoint(port)],
        ready_pattern=r"^READY (\S+)",
    )


def open_client(port):
    """A Zenoh client session of the router on ``port``."""
    import zenoh

    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", f'["{router_endpoint(port)}"]')
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf)


def type_hash(pkg, kind, name):
    """The REP-2016 hash the ROS wheels install for ``pkg/kind/name``."""
    prefix = Path(sys.prefix)
    f = prefix / "share" / pkg / kind / f"{name}.json"
    data = json.loads(f.read_text())
    for h in data["type_hashes"]:
        if h["type_name"] == f"{pkg}/{kind}/{name}":
            return h["hash_string"]
    raise KeyError(f"{pkg}/{kind}/{name} in {f}")


def dds_type(pkg, kind, name):
    return f"{pkg}::{kind}::dds_::{name}_"


def data_key(domain_id, topic, pkg, kind, name, hash_=None):
    return f"{domain_id}/{topic.strip('/')}/{dds_type(pkg, kind, name)}/{hash_ or type_hash(pkg, kind, name)}"


def attachment(seq, gid=b"\x42" * 16):
    return struct.pack("<qq", seq, time.time_ns()) + b"\x10" + gid


def parse_attachment(raw):
    seq, ts = struct.unpack_from("<qq", raw, 0)
    assert raw[16] == 0x10 and len(raw) == 33, raw
    return seq, ts, raw[17:]


class CdrWriter:
    def __init__(self):
        self.b = bytearray()

    def _align(self, n):
        self.b += b"\0" * (-len(self.b) % n)

    def u8(self, v):
        self.b += struct.pack("<B", v)

    def i32(self, v):
        self._align(4)
        self.b += struct.pack("<i", v)

    def u32(self, v):
        self._align(4)
        self.b += struct.pack("<I", v)

    def u64(self, v):
        self._align(8)
        self.b += struct.pack("<Q", v)

    def f64(self, v):
        self._align(8)
        self.b += struct.pack("<d", v)

    def string(self, s):
        raw = s.encode() + b"\0"
        self.u32(len(raw))
        self.b += raw

    def strings(self, items):
        self.u32(len(items))
        for s in items:
            self.string(s)

    def header(self, t_s, frame_id):
        sec = int(t_s // 1)
        self.i32(sec)
        self.u32(int(round((t_s - sec) * 1e9)))
        self.string(frame_id)

    def finish(self):
        return b"\x00\x01\x00\x00" + bytes(self.b)


class CdrReader:
    def __init__(self, payload):
        assert payload[:2] == b"\x00\x01", f"not little-endian CDR: {payload[:4]!r}"
        self.b = payload[4:]
        self.i = 0

    def _align(self, n):
        self.i += -self.i % n

    def _take(self, fmt, size):
        self._align(size)
        (v,) = struct.unpack_from("<" + fmt, self.b, self.i)
        self.i += size
        return v

    def u8(self):
        v = self.b[self.i]
        self.i += 1
        return v

    def i32(self):
        return self._take("i", 4)

    def u32(self):
        return self._take("I", 4)

    def i64(self):
        return self._take("q", 8)

    def f64(self):
        return self._take("d", 8)

    def string(self):
        n = self.u32()
        s = self.b[self.i : self.i + n - 1].decode()
        self.i += n
        return s

    def seq(self, item):
        return [item() for _ in range(self.u32())]

    def header(self):
        sec = self.i32()
        nsec = self.u32()
        return sec + nsec * 1e-9, self.string()

    def vector3(self):
        return (self.f64(), self.f64(), self.f64())

    def parameter_value(self):
        """rcl_interfaces/ParameterValue: (type, value of that type)."""
        t = self.u8()
        b = self.u8()
        i = self.i64()
        d = self.f64()
        s = self.string()
        self.seq(self.u8)
        self.seq(self.u8)
        ints = self.seq(self.i64)
        doubles = self.seq(self.f64)
        strings = self.seq(self.string)
        return t, {1: b != 0, 2: i, 3: d, 4: s, 7: ints, 8: doubles, 9: strings}.get(t)


def float64(payload):
    return CdrReader(payload).f64()


def vector3_stamped(payload):
    r = CdrReader(payload)
    stamp, frame = r.header()
    return stamp, frame, r.vector3()


class Taps:
    """Zenoh subscriptions of some topics of one domain, with every sample
    kept as (arrival, key, payload bytes, attachment). ``topics`` is a list
    (any type and hash) or a dict of topic to ROS type ``pkg/msg/Name``:
    then the exact key of that type with the hash the wheels install, as a
    C++ rmw_zenoh subscription declares it."""

    def __init__(self, session, domain_id, topics):
        self.samples = {t: [] for t in topics}
        self._subs = []
        for t in topics:
            if isinstance(topics, dict):
                key = data_key(domain_id, t, *topics[t].split("/"))
            else:
                key = f"{domain_id}/{t.strip('/')}/*/*"
            self._subs.append(session.declare_subscriber(key, self._on(t)))

    def _on(self, topic):
        def cb(sample):
            att = sample.attachment.to_bytes() if sample.attachment is not None else None
            self.samples[topic].append((time.monotonic(), str(sample.key_expr), sample.payload.to_bytes(), att))

        return cb

    def latest(self, topic):
        s = self.samples[topic]
        return s[-1] if s else None

    def wait(self, predicate, timeout, what):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return
            time.sleep(0.05)
        raise AssertionError(f"timed out after {timeout} s waiting for {what}")

    def close(self):
        for s in self._subs:
            s.undeclare()


def call(session, key, request, seq=1, timeout=5.0):
    """A service request over Zenoh (a get on the server's queryable), as
    rmw_zenoh's client makes it; returns the replies' (key, payload,
    attachment)."""
    replies = session.get(key, payload=request, attachment=attachment(seq), timeout=timeout)
    out = []
    for reply in replies:
        if reply.ok is None:
            raise AssertionError(f"error reply from {key}: {reply.err.payload.to_bytes()!r}")
        att = reply.ok.attachment.to_bytes() if reply.ok.attachment is not None else None
        out.append((str(reply.ok.key_expr), reply.ok.payload.to_bytes(), att))
    return out


def liveliness_keys(session, domain_id, timeout=5.0):
    return [str(r.ok.key_expr) for r in session.liveliness().get(f"@ros2_lv/{domain_id}/**", timeout=timeout) if r.ok]


def wait_for_port(port, timeout=10.0):
    """Until something listens on 127.0.0.1:port (the router)."""
    import socket

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.05)
    raise AssertionError(f"nothing listens on 127.0.0.1:{port}")


__all__ = [
    "CdrReader",
    "CdrWriter",
    "Taps",
    "attachment",
    "call",
    "data_key",
    "dds_type",
    "float64",
    "liveliness_keys",
    "open_client",
    "parse_attachment",
    "start_router",
    "type_hash",
    "vector3_stamped",
    "wait_for_port",
    "zenoh_env",
]
