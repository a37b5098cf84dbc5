#!/usr/bin/env bash
# What SROS2 costs (issue 15): latency, CPU and memory of guidance_node with
# DDS Security and without, inside a private network namespace created
# here. Needs the release binaries built with --features security (built
# here). See BENCHMARKS.md, "Security".
#
#   bench/security.sh                    # 3 rounds of 30 s each way (~4 min)
#   bench/security.sh --rounds 1 --seconds 10
#
# Results: target/bench/security.json and a table on stdout.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/bench/netns.sh"
if [[ "${PRIVATE_NET_INSIDE:-}" != 1 ]]; then
  build_release
fi
enter_private_net "$ROOT/bench/security.sh" "$@"
export CARGO_NET_OFFLINE=true
exec python3 "$ROOT/bench/security.py" "$@"
