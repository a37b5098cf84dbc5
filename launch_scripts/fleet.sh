#!/usr/bin/env bash
# A fleet of N vessel + guidance pairs on one DDS domain, without a ROS
# install: pair k runs vessel_sim_node and guidance_node in namespace
# /vessel_k (`-r __ns:=/vessel_k`), with the Section VI parameter files and
# its own scenario: current of FLEET_CURRENT_SPEED m/s (default 1.0) toward
# -40 + (k - 1) * 360 / N degrees, so the N currents are spread all round.
# Localhost-only discovery (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless
# set). Runs until Ctrl-C / SIGTERM, then stops every node it started.
#
# --container: two processes instead of 2N, as component containers: one
# `vessel_sim_node --fleet vessel_1,...,vessel_N` and one `guidance_node
# --fleet ...` (one participant each), the same nodes, names, parameters
# and currents (a params file with a /vessel_k/vessel_sim section per pair,
# written to the log folder).
#
#   launch_scripts/fleet.sh 5
#   launch_scripts/fleet.sh --container 50
#   launch_scripts/fleet.sh 20 -p rate_hz:=10.0     # extra --ros-args for every node
#
# Environment:
#   FLEET_RATE_HZ        sim publication rate, default 20
#   FLEET_CURRENT_SPEED  current speed of every pair, m/s, default 1.0
#   FLEET_LOG_DIR        the nodes' logs (default: a new temporary folder)
#   FLEET_PID_FILE       if set, "k role pid current_direction_deg" lines are written there
#                        (with --container every pair names the two containers' pids)
#   FLEET_NO_BUILD=1     do not run cargo build first
#   FLEET_BIN_DIR        where the binaries are (default target/release)
#
# Each pair's truth is on /vessel_k/sim/current_truth, its estimate on
# /vessel_k/guidance/current/*, its status in /diagnostics.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
container=0
if [[ "${1:-}" == --container ]]; then
  container=1
  shift
fi
n=${1:?usage: fleet.sh [--container] N [extra --ros-args ...]}
shift
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "fleet.sh: N must be a positive integer, got '$n'" >&2; exit 2; }
cd "$root"
if [[ "${FLEET_NO_BUILD:-}" != 1 ]]; then
  cargo build --release --bins --quiet
fi
bin=${FLEET_BIN_DIR:-$root/target/release}
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
rate=${FLEET_RATE_HZ:-20}
speed=${FLEET_CURRENT_SPEED:-1.0}
logs=${FLEET_LOG_DIR:-$(mktemp -d -t fleet.XXXXXX)}
mkdir -p "$logs"
pidfile=${FLEET_PID_FILE:-}
[[ -n "$pidfile" ]] && : >"$pidfile"

pids=()
stop_all() {
  trap - INT TERM EXIT
  if ((${#pids[@]})); then
    kill -TERM "${pids[@]}" 2>/dev/null || true
    wait "${pids[@]}" 2>/dev/null || true
  fi
}
trap stop_all INT TERM EXIT

direction() {
  awk -v k="$1" -v n="$n" 'BEGIN { d = -40 + (k - 1) * 360 / n; while (d > 180) d -= 360; printf "%.3f", d }'
}

if ((container)); then
  names=()
  sim_params="$logs/fleet_sim_params.yaml"
  cp msg_config/vessel_sim_node.yaml "$sim_params"
  for ((k = 1; k <= n; k++)); do
    names+=("vessel_$k")
    printf '\n/vessel_%d/vessel_sim:\n  ros__parameters:\n    rate_hz: %s\n    current_speed_m_s: %s\n    current_direction_deg: %s\n' \
      "$k" "$rate" "$speed" "$(direction "$k")" >>"$sim_params"
  done
  fleet=$(IFS=,; echo "${names[*]}")
  "$bin/vessel_sim_node" --fleet "$fleet" --ros-args --params-file "$sim_params" "$@" \
    >"$logs/sim_container.log" 2>&1 &
  sim_pid=$!
  pids+=("$sim_pid")
  "$bin/guidance_node" --fleet "$fleet" --ros-args --params-file msg_config/guidance_node.yaml "$@" \
    >"$logs/guidance_container.log" 2>&1 &
  guidance_pid=$!
  pids+=("$guidance_pid")
  if [[ -n "$pidfile" ]]; then
    for ((k = 1; k <= n; k++)); do
      echo "$k sim $sim_pid $(direction "$k")" >>"$pidfile"
      echo "$k guidance $guidance_pid $(direction "$k")" >>"$pidfile"
    done
  fi
  echo "fleet: $n pairs up in two containers (/vessel_1 .. /vessel_$n), logs in $logs; Ctrl-C stops them" >&2
  [[ -n "$pidfile" ]] && echo "up" >>"$pidfile"
  wait -n "${pids[@]}" || true
  exit 0
fi

for ((k = 1; k <= n; k++)); do
  dir=$(direction "$k")
  ns=/vessel_$k
  "$bin/vessel_sim_node" --ros-args --params-file msg_config/vessel_sim_node.yaml -r "__ns:=$ns" \
    -p "rate_hz:=$rate" -p "current_speed_m_s:=$speed" -p "current_direction_deg:=$dir" "$@" \
    >"$logs/sim_$k.log" 2>&1 &
  pids+=($!)
  [[ -n "$pidfile" ]] && echo "$k sim $! $dir" >>"$pidfile"
  "$bin/guidance_node" --ros-args --params-file msg_config/guidance_node.yaml -r "__ns:=$ns" "$@" \
    >"$logs/guidance_$k.log" 2>&1 &
  pids+=($!)
  [[ -n "$pidfile" ]] && echo "$k guidance $! $dir" >>"$pidfile"
done
echo "fleet: $n pairs up (/vessel_1 .. /vessel_$n), logs in $logs; Ctrl-C stops them" >&2
[[ -n "$pidfile" ]] && echo "up" >>"$pidfile"
# Until a signal, or until any node ends.
wait -n "${pids[@]}" || true
