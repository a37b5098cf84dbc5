#!/usr/bin/env bash
# The project's test command (tier 1, about 20 minutes on a clean 2-core
# machine):
#
#   ./tests/run_all.sh            tier 1
#   ./tests/run_all.sh --tier 2   the second tier alone (after tier 1: it
#                                 uses tier 1's build)
#   ./tests/run_all.sh --all      both, one after the other (what CI runs
#                                 when its time allows; .ci/run)
#
# 1. Outside any network namespace (needs crates.io / PyPI): fetch crates,
#    create the Python venvs .venv/jazzy, .venv/kilted (rclpy) and
#    .venv/colcon (colcon, colcon-ros-cargo, cargo-ament-build) if missing.
# 2. Re-executes itself in a fresh private network namespace that has only a
#    loopback interface, so no DDS traffic can leave this machine. As root:
#    `unshare --net`; otherwise `unshare --user --map-root-user --net`.
#    If PRIVATE_NET_INSIDE=1 is already set, it checks that only `lo`
#    exists and does not nest.
# 3. Inside, tier 1: one release build with the security feature serves
#    everything: cargo test of the whole workspace (libraries, binaries,
#    integration tests, then doc tests), the examples, then the rclpy tests
#    on those binaries: Kilted's suite but Zenoh's tests and the long ones
#    (marked tier2), and Jazzy's wire check (test_smoke.py) and type hashes
#    (test_type_hashes.py). Release,
#    because the rclpy tests run the nodes at 10-100x real time (SROS2
#    among them): on a debug build they miss steps.
#    Tier 2: the benches, run once as tests; the rest of Jazzy's suite (the
#    3-minute participant churn among it); the zenoh,security build (about
#    8 minutes more) with the ROS crate's feature unit tests and the Zenoh
#    rclpy tests (Kilted's venv); Kilted's long tests; the unit tests
#    of the patched RustDDS (crates/rustdds, with its security feature:
#    upstream's 700 and those of the patches) and of the patched
#    ros2-client (crates/ros2-client); the ROS package check
#    (tests/colcon_package.sh: colcon
#    build, release, no features, as a ROS user builds it); the soak
#    (tests/soak.sh's test: an hour of simulated time over DDS with
#    faults); and the unit tests of the product and the ROS crate in that
#    default build.
#
# Ends with a summary line "run_all: N passed, N failed, N skipped" and exits
# non-zero if anything failed.
#
# Disk: it prints the free space before each step, and removes the patched
# RustDDS's and ros2-client's own builds (target/rustdds,
# target/ros2-client) once their tests have run, since
# nothing later needs it; with RUN_ALL_PRUNE=1 (CI sets it) also the debug
# build (target/debug) once nothing later in the run needs it.
# Incremental compilation is off (CARGO_INCREMENTAL=0 unless set): it only
# helps the next edit, and adds about half again to what the debug build
# writes (3.1 GB on 5.8 GB here, before line tables).
#
# Environment knobs: PYTHON (interpreter for new venvs, default python3),
# ROS_DOMAIN_ID (default 0), RUN_ALL_DISTROS (default "jazzy kilted": the
# rclpy suites to run; " " runs none).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SELF="$ROOT/tests/run_all.sh"
DISTROS="${RUN_ALL_DISTROS:-jazzy kilted}"
cd "$ROOT"

case "${1:-}" in
  "") TIERS="1" ;;
  --tier) case "${2:-}" in 1 | 2) TIERS="$2" ;; *) echo "usage: $0 [--tier 1|2 | --all]" >&2; exit 2 ;; esac ;;
  --all) TIERS="1 2" ;;
  *) echo "usage: $0 [--tier 1|2 | --all]" >&2; exit 2 ;;
esac
tier() { [[ " $TIERS " == *" $1 "* ]]; }

log() { printf '[run_all] %s\n' "$*" >&2; }
source "$ROOT/tests/private_net.sh"

# ---------------------------------------------------------------- outside --
venv_ok() { [[ -x "$ROOT/.venv/$1/bin/python" && -f "$ROOT/.venv/$1/.installed" ]]; }

create_venv() {
  local distro=$1 req="$ROOT/tests/python/requirements-$1.txt" dir="$ROOT/.venv/$1"
  local py="${PYTHON:-python3}"
  if ! command -v "$py" >/dev/null; then
    log "no $py: install Python 3.10-3.13 (the ROS wheels are cp310-cp313) or set PYTHON"
    return 1
  fi
  if ! "$py" -c 'import sys; sys.exit(0 if (3, 10) <= sys.version_info[:2] <= (3, 13) else 1)'; then
    log "$py is $("$py" -V 2>&1); the ROS wheels on PyPI need Python 3.10-3.13: set PYTHON"
    return 1
  fi
  log "creating $dir from $(basename "$req") (about 270 MB, ~30 s)"
  rm -rf "$dir"
  "$py" -m venv "$dir" &&
    "$dir/bin/python" -m pip install -q --disable-pip-version-check -r "$req" &&
    sha256sum "$req" >"$dir/.installed"
}

if [[ "${PRIVATE_NET_INSIDE:-}" != 1 ]]; then
  if ! cargo fetch --locked >/dev/null 2>&1 && ! cargo fetch; then
    log "cargo fetch failed; continuing with whatever is cached"
  fi
  # The patched RustDDS is its own workspace (upstream's Cargo.lock), for its
  # unit tests' dev-dependencies.
  cargo fetch --locked --manifest-path crates/rustdds/Cargo.toml >/dev/null 2>&1 ||
    log "cargo fetch of crates/rustdds failed; its unit tests may not build"
  if tier 2; then
    cargo fetch --locked --manifest-path crates/ros2-client/Cargo.toml >/dev/null 2>&1 ||
      log "cargo fetch of crates/ros2-client failed; its unit tests may not build"
  fi
  for d in $DISTROS; do
    # Re-create when missing or when its requirements file changed.
    if ! venv_ok "$d" || ! sha256sum --status -c "$ROOT/.venv/$d/.installed" 2>/dev/null; then
      create_venv "$d" || log "could not create .venv/$d (its tests will fail)"
    fi
  done

  # colcon, colcon-ros-cargo and cargo-ament-build for the ROS package check.
  if tier 2; then
    "$ROOT/tests/colcon_package.sh" --install-tools || log "could not create .venv/colcon (the package check will fail)"
  fi

  log "entering a private network namespace"
fi
enter_private_net "$SELF" "$@"

export CARGO_NET_OFFLINE=true
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-0}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
unset ROS_LOCALHOST_ONLY _ROS_WHEELS_BOOTSTRAP_COMPLETE
# The one build of tier 1: release with SROS2 (the security tests need
# it); the rclpy tests run its binaries. Tier 2 adds Zenoh.
FEATURES=(--release --features adaptive_los/security)
ZENOH_FEATURES=(--release --features adaptive_los/zenoh,adaptive_los/security)
export ADAPTIVE_LOS_BIN_DIR="$ROOT/target/release"
export ROS_ECHO_BIN="$ADAPTIVE_LOS_BIN_DIR/examples/ros_echo"

LOGDIR="$ROOT/target/run_all"
mkdir -p "$LOGDIR"
passed=0 failed=0 skipped=0
steps=()

# count_cargo LOG / count_pytest LOG: add a log's test counts to the totals
# and set $counted (no command substitution: the totals are globals).
counted=0
count_cargo() {
  local p f i
  read -r p f i < <(grep -E '^test result:' "$1" |
    sed -E 's/.* ([0-9]+) passed; ([0-9]+) failed; ([0-9]+) ignored.*/\1 \2 \3/' |
    awk '{p+=$1; f+=$2; i+=$3} END {print p+0, f+0, i+0}')
  passed=$((passed + p)) failed=$((failed + f)) skipped=$((skipped + i)) counted=$((p + f + i))
}

# pytest's last line: "1 failed, 15 passed, 2 skipped, 1 error in 3.1s".
count_pytest() {
  local line n kind p=0 f=0 s=0
  line="$(grep -E '[0-9]+ (passed|failed|errors?|skipped)' "$1" | tail -1 || true)"
  for kind in passed failed errors error skipped; do
    n="$(grep -oE "[0-9]+ $kind\b" <<<"$line" | grep -oE '^[0-9]+' || true)"
    n="${n:-0}"
    case $kind in passed) p=$n ;; failed | error | errors) f=$((f + n)) ;; skipped) s=$n ;; esac
  done
  passed=$((passed + p)) failed=$((failed + f)) skipped=$((skipped + s)) counted=$((p + f + s))
}

# run_step NAME COUNTER CMD...: run, tee to a log, count tests; a failing
# command that reported no failing test counts as one failure, and so does
# a test step (COUNTER cargo or pytest) that ran no test.
run_step() {
  local name=$1 counter=$2 logf="$LOGDIR/$1.log" rc=0 before=$failed start=$SECONDS
  shift 2
  log "=== $name: $* (disk free: $(df -h --output=avail "$ROOT/target" 2>/dev/null | tail -1 | tr -d ' '))"
  "$@" 2>&1 | tee "$logf" || rc=$?
  counted=0
  case $counter in
    cargo) count_cargo "$logf" ;;
    pytest) count_pytest "$logf" ;;
  esac
  if [[ $rc -ne 0 && $failed -eq $before ]]; then failed=$((failed + 1)); fi
  # A test step that ran nothing (a filter that no longer matches) fails.
  if [[ $counter != none && $counted -eq 0 ]]; then
    log "$name ran no test"
    failed=$((failed + 1)) rc=1
  fi
  steps+=("$(printf '%-20s %-4s %4s tests %4ss' "$name" "$([[ $rc -eq 0 ]] && echo ok || echo FAIL)" "$counted" "$((SECONDS - start))")")
  return 0
}

# pytest_suite DISTRO NAME ARGS...: one rclpy suite of DISTRO's venv.
pytest_suite() {
  local d=$1 name=$2
  shift 2
  if venv_ok "$d"; then
    run_step "$name" pytest env ROS_DISTRO="$d" "$ROOT/.venv/$d/bin/python" -m pytest -q \
      -p no:cacheprovider -W ignore::DeprecationWarning "$@"
  else
    log "=== $name: .venv/$d missing (create it by running ./tests/run_all.sh outside a namespace, with PyPI reachable)"
    failed=$((failed + 1))
    steps+=("$(printf '%-20s %-4s' "$name" FAIL) (no venv)")
  fi
}
has_distro() { [[ " $DISTROS " == *" $1 "* ]]; }
PY="$ROOT/tests/python"
# Jazzy's wire check in tier 1 (Fast DDS 2.14 against ros2-client: the
# message types, QoS, remaps, parameter services, signals); the rest of
# its suite is tier 2.
JAZZY_TIER1=("$PY/test_smoke.py" "$PY/test_type_hashes.py")

ZENOH_TESTS="$PY/test_zenoh.py"

if tier 1; then
  # Libraries, binaries and integration tests; the examples are built (not
  # as tests: they have none) under the names the rclpy tests run, and the
  # benches run in tier 2.
  run_step cargo-test cargo cargo test --workspace --lib --bins --tests "${FEATURES[@]}" --no-fail-fast
  run_step cargo-doctest cargo cargo test --workspace --doc "${FEATURES[@]}"
  run_step cargo-build-examples none cargo build --workspace --examples "${FEATURES[@]}"
  if has_distro kilted; then pytest_suite kilted pytest-kilted -m "not tier2" --ignore "$ZENOH_TESTS" "$PY"; fi
  if has_distro jazzy; then pytest_suite jazzy pytest-jazzy-wire "${JAZZY_TIER1[@]}"; fi
fi

if tier 2; then
  if [[ ! -x "$ADAPTIVE_LOS_BIN_DIR/guidance_node" || ! -x "$ROS_ECHO_BIN" ]]; then
    log "tier 2 starts on tier 1's build: building it"
    run_step cargo-build none cargo build --workspace --bins --examples "${FEATURES[@]}"
  fi
  # The benches once each, as tests (criterion's test mode; it prints
  # no "test result" line, so the exit code decides).
  run_step cargo-test-benches none cargo test --workspace --benches "${FEATURES[@]}"
  if has_distro jazzy; then
    skip=(--ignore "$ZENOH_TESTS")
    for f in "${JAZZY_TIER1[@]}"; do skip+=(--ignore "$f"); done
    pytest_suite jazzy pytest-jazzy-rest "${skip[@]}" "$PY"
  fi
  # Zenoh: the feature build replaces tier 1's binaries (a superset).
  run_step cargo-build-zenoh none cargo build --workspace --bins --examples "${ZENOH_FEATURES[@]}"
  run_step cargo-test-zenoh cargo cargo test -p adaptive_los -p adaptive_los_ros --lib "${ZENOH_FEATURES[@]}"
  # On Kilted: its venv has eclipse-zenoh (test_zenoh.py's independent
  # client), Jazzy's has not.
  if has_distro kilted; then pytest_suite kilted pytest-kilted-zenoh "$ZENOH_TESTS"; fi
  if has_distro kilted; then pytest_suite kilted pytest-kilted-long -m tier2 --ignore "$ZENOH_TESTS" "$PY"; fi
  if [[ "${RUN_ALL_PRUNE:-0}" == 1 && -d "$ROOT/target/debug" ]]; then
    log "RUN_ALL_PRUNE=1: removing target/debug"
    rm -rf "$ROOT/target/debug"
  fi
  # Its own workspace ignores this one's profiles: line tables only here too.
  # With security (OpenSSL from source, as the nodes' security build), so
  # that padded-encoded-payload's unit tests run with the rest.
  run_step rustdds-patched cargo env CARGO_PROFILE_DEV_DEBUG=line-tables-only \
    cargo test --locked --manifest-path crates/rustdds/Cargo.toml --lib \
    --features security,build_openssl --target-dir "$ROOT/target/rustdds"
  rm -rf "$ROOT/target/rustdds"
  # The patched ros2-client likewise (its own dependency on rustdds is
  # crates.io's there).
  run_step ros2-client-patched cargo env CARGO_PROFILE_DEV_DEBUG=line-tables-only \
    cargo test --locked --manifest-path crates/ros2-client/Cargo.toml --lib --target-dir "$ROOT/target/ros2-client"
  rm -rf "$ROOT/target/ros2-client"
  # colcon builds the package as a ROS user would (release, no features)
  # into this checkout's target/; the soak and the plain unit tests below
  # reuse that build.
  run_step colcon-package pytest "$ROOT/tests/colcon_package.sh"
  run_step soak cargo cargo test --release --test soak -- --ignored --nocapture
  run_step cargo-test-plain cargo cargo test --release -p adaptive_los -p adaptive_los_ros --lib --bins
fi

echo
printf '%s\n' "${steps[@]}"
echo "run_all: $passed passed, $failed failed, $skipped skipped"
[[ $failed -eq 0 ]]
