#!/usr/bin/env bash
# Footprint of guidance_node and vessel_sim_node at 50 Hz over 60 s, next to
# the rclpy anchor (Jazzy and Kilted venvs), inside a private network
# namespace created here. See BENCHMARKS.md.
#
#   bench/footprint.sh                  # ~5 min: rust pair, rust pair with glibc's default arenas, rclpy anchors
#   bench/footprint.sh --distros jazzy --window 30
#
# Results: target/bench/footprint.json and a table on stdout.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/bench/netns.sh"
if [[ "${PRIVATE_NET_INSIDE:-}" != 1 ]]; then
  build_release
  check_venvs
fi
enter_private_net "$ROOT/bench/footprint.sh" "$@"
export CARGO_NET_OFFLINE=true
exec python3 "$ROOT/bench/footprint.py" "$@"
