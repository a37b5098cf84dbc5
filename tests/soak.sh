#!/usr/bin/env bash
# Soak test: one hour of simulated time of the closed loop over DDS with the
# sim node's faults on (10 % drops, 20 ms latency + 0-50 ms jitter, NaN
# bursts, a compass glitch), at time scale 100; then checks VmRSS growth of
# both nodes and the final outputs. Not in the default run: the second tier
# (./tests/run_all.sh --tier 2) runs its test.
#
#   ./tests/soak.sh
#
# Environment: SOAK_SIM_S (simulated seconds, default 3600), SOAK_TIME_SCALE
# (default 100). Like run_all.sh it runs DDS only inside a private network
# namespace with a loopback interface alone.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

source "$ROOT/tests/private_net.sh"
if [[ "${PRIVATE_NET_INSIDE:-}" != 1 ]]; then
  cargo test --release --test soak --no-run
fi
enter_private_net "$0" "$@"
export CARGO_NET_OFFLINE=true ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
unset ROS_LOCALHOST_ONLY
exec cargo test --release --test soak -- --ignored --nocapture
