# Sourced by the DDS benchmark scripts (bench/*.sh). `enter_private_net`
# (from tests/private_net.sh, the recipe of tests/run_all.sh) re-executes
# the calling script inside a fresh private network namespace with only a
# loopback interface, so no DDS traffic of a benchmark can leave the machine
# or meet another run.
#
#   source "$ROOT/bench/netns.sh"; enter_private_net "$0" "$@"

source "$ROOT/tests/private_net.sh"


# Release binaries and examples (the nodes and the ros2-client relay), with
# the features tests/run_all.sh builds: Zenoh (bench/middleware.sh,
# bench/fleet.sh --rmw zenoh) and SROS2 (bench/security.sh).
build_release() {
  # Another build's binaries (ADAPTIVE_LOS_BENCH_BIN_DIR, bench/benchlib.py)
  # are taken as they are.
  [[ -n "${ADAPTIVE_LOS_BENCH_BIN_DIR:-}" ]] && return 0
  (cd "$ROOT" && cargo build --release --features zenoh,security --bins --examples --quiet)
}

# The rclpy venvs are made by tests/run_all.sh; say so if one is missing.
check_venvs() {
  local d
  for d in ${1:-jazzy kilted}; do
    [[ -x "$ROOT/.venv/$d/bin/python" ]] ||
      echo "note: .venv/$d is missing; run ./tests/run_all.sh once (outside a namespace) to create it" >&2
  done
}
