#!/usr/bin/env bash
# Memory of one idle guidance_node on DDS in the build without features
# (target/plain) and in the zenoh,security build (target/release): VmRSS,
# anonymous and file-backed, PSS, and the resident and dirty part of each
# mapping of the binary; then the sections that explain it. Inside a
# private network namespace created here. See BENCHMARKS.md, "Memory of
# the feature build".
#
#   bench/memory_builds.sh             # builds both if needed (the plain one ~20 min the first time)
#   bench/memory_builds.sh --no-build
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/bench/netns.sh"
PLAIN="$ROOT/target/plain/release/guidance_node"
FEATURES="$ROOT/target/release/guidance_node"
if [[ "${PRIVATE_NET_INSIDE:-}" != 1 ]]; then
  if [[ "${1:-}" != --no-build ]]; then
    build_release
    (cd "$ROOT" && CARGO_TARGET_DIR="$ROOT/target/plain" cargo build --release --bins -p adaptive_los --quiet)
  fi
  for b in "$PLAIN" "$FEATURES"; do
    echo "== $(realpath --relative-to="$ROOT" "$b"): $(stat -c %s "$b") bytes"
    readelf -SW "$b" | sed 's/^ *\[ *[0-9]*\]//' | while read -r name _ _ _ size _; do
      case $name in .text | .rodata | .rela.dyn | .relr.dyn | .data.rel.ro | .eh_frame) printf '   %-14s %8d kB\n' "$name" $((16#$size / 1024)) ;; esac
    done
  done
fi
enter_private_net "$ROOT/bench/memory_builds.sh" --no-build
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
domain=20
for b in "$PLAIN" "$FEATURES"; do
  domain=$((domain + 1))
  ROS_DOMAIN_ID=$domain "$b" --ros-args --params-file "$ROOT/msg_config/guidance_node.yaml" >/dev/null 2>&1 &
  pid=$!
  sleep 8
  echo "== $(realpath --relative-to="$ROOT" "$b"), idle 8 s"
  python3 - "$pid" "$b" <<'PY'
import re, sys
pid, binary = sys.argv[1], sys.argv[2]
def fields(path):
    return {k: v.split()[0] for k, _, v in (l.partition(":") for l in open(path)) if v.split()}
status, roll = fields(f"/proc/{pid}/status"), fields(f"/proc/{pid}/smaps_rollup")
mb = lambda kb: int(kb) / 1024
print(f"   VmRSS {mb(status['VmRSS']):.2f} MB = anon {mb(status['RssAnon']):.2f} + file {mb(status['RssFile']):.2f}; "
      f"PSS {mb(roll['Pss']):.2f} MB; threads {status['Threads']}")
agg, cur = {}, None
for line in open(f"/proc/{pid}/smaps"):
    m = re.match(r"^[0-9a-f]+-[0-9a-f]+ (\S+) \S+ \S+ \S+\s*(.*)$", line)
    if m:
        path = m.group(2)
        name = f"binary {m.group(1)}" if path == binary else (path if path.startswith("[") else "libraries" if path else "[anon]")
        cur = agg.setdefault(name, [0, 0])
    elif cur is not None and line.startswith(("Rss:", "Anonymous:")):
        # Anonymous, not Private_Dirty: a page of a freshly linked binary
        # is dirty in the page cache until written back, not private.
        cur[0 if line.startswith("Rss:") else 1] += int(line.split()[1])
for name, (rss, dirty) in sorted(agg.items(), key=lambda kv: -kv[1][0]):
    if rss >= 100:
        print(f"   {name:18s} resident {rss / 1024:6.2f} MB, private (copied on write) {dirty / 1024:6.2f} MB")
PY
  kill -INT "$pid"
  wait "$pid" || true
done
