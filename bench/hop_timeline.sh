#!/usr/bin/env bash
# The DDS hop, message by message (issue 26): the latency probe (rclpy,
# Kilted venv) at 20 Hz against one target, with a kernel trace of both
# processes (perf: sched_switch, sched_wakeup, every syscall's entry and
# exit), cut into segments by bench/hop_timeline.py. Inside a private
# network namespace created here. Needs perf with tracepoint access (root,
# or kernel.perf_event_paranoid <= -1). See BENCHMARKS.md, "The DDS hop".
#
#   bench/hop_timeline.sh                          # relay_rs, then guidance_node, 12 s each
#   bench/hop_timeline.sh --targets relay_rs --seconds 20
#   bench/hop_timeline.sh --bin-dir target/other/release --label other   # another build, same harness
#
# Results: target/bench/hop_<label>_<target>.json and a table per target.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/bench/netns.sh"
targets="relay_rs guidance_node"
seconds=12
bin_dir="$ROOT/target/release"
label=head
args=("$@")
while [[ $# -gt 0 ]]; do
  case $1 in
    --targets) targets=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --bin-dir) bin_dir=$(realpath "$2"); shift 2 ;;
    --label) label=$2; shift 2 ;;
    -h | --help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
if [[ "${PRIVATE_NET_INSIDE:-}" != 1 ]]; then
  command -v perf >/dev/null || { echo "needs perf (linux-perf)" >&2; exit 2; }
  [[ "$bin_dir" == "$ROOT/target/release" ]] && build_release
  check_venvs kilted
fi
enter_private_net "$ROOT/bench/hop_timeline.sh" "${args[@]}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST RMW_IMPLEMENTATION=rmw_fastrtps_cpp ROS_DISTRO=kilted
py="$ROOT/.venv/kilted/bin/python"
out="$ROOT/target/bench"
mkdir -p "$out"
domain=60
for t in $targets; do
  domain=$((domain + 1))
  export ROS_DOMAIN_ID=$domain
  case $t in
    relay_rs) argv=("$bin_dir/examples/relay" --ros-args -r __ns:=/vessel) ;;
    guidance_node) argv=("$bin_dir/guidance_node" --ros-args -r __ns:=/vessel
      --params-file "$ROOT/msg_config/guidance_node.yaml") ;;
    *) echo "unknown target $t" >&2; exit 2 ;;
  esac
  "${argv[@]}" >"$out/hop_${label}_${t}_target.log" 2>&1 &
  target_pid=$!
  "$py" "$ROOT/bench/latency_probe.py" --mode dds --rate 20 --count $((seconds * 20)) --warmup 40 \
    --out "$out/hop_${label}_${t}_probe.json" >"$out/hop_${label}_${t}_probe.log" 2>&1 &
  probe_pid=$!
  # Discovery and the 2 s warm-up first; the trace ends before the probe does.
  sleep 4
  perf record -q -o "$out/hop_${label}_${t}.data" \
    -e sched:sched_switch,sched:sched_wakeup,raw_syscalls:sys_enter,raw_syscalls:sys_exit \
    -p "$target_pid,$probe_pid" -- sleep $((seconds - 3)) 2>/dev/null
  wait "$probe_pid" || echo "probe failed: $out/hop_${label}_${t}_probe.log" >&2
  kill -INT "$target_pid" 2>/dev/null || true
  wait "$target_pid" || true
  perf script -i "$out/hop_${label}_${t}.data" --ns -F comm,pid,tid,cpu,time,event,trace \
    >"$out/hop_${label}_${t}.txt" 2>/dev/null
  rm -f "$out/hop_${label}_${t}.data"
  python3 "$ROOT/bench/hop_timeline.py" "$out/hop_${label}_${t}.txt" --target-pid "$target_pid" \
    --probe-pid "$probe_pid" --probe-json "$out/hop_${label}_${t}_probe.json" --label "$label $t" \
    --out "$out/hop_${label}_${t}.json"
  rm -f "$out/hop_${label}_${t}.txt"
done
