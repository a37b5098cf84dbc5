#!/usr/bin/env bash
# DDS against Zenoh (issue 15): latency, CPU and memory of guidance_node and
# the ros2-client relay on each middleware, with the UDP floor; inside a
# private network namespace created here. Needs the release binaries built
# with --features zenoh and the Kilted venv (eclipse-zenoh). See BENCHMARKS.md.
#
#   bench/middleware.sh                        # 2 rounds, 20 and 200 Hz (~7 min)
#   bench/middleware.sh --rounds 1 --rates 20 --seconds 10
#
# Results: target/bench/middleware.json and a table on stdout.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/bench/netns.sh"
if [[ "${PRIVATE_NET_INSIDE:-}" != 1 ]]; then
  build_release
  check_venvs kilted
fi
enter_private_net "$ROOT/bench/middleware.sh" "$@"
export CARGO_NET_OFFLINE=true
exec python3 "$ROOT/bench/middleware.py" "$@"
