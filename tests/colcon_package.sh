#!/usr/bin/env bash
# The ROS 2 package check, run by tests/run_all.sh:
#
#   tests/colcon_package.sh --install-tools   # needs PyPI: .venv/colcon
#   tests/colcon_package.sh                   # offline: build and check
#
# Builds this repository with colcon + colcon-ros-cargo + cargo-ament-build
# (versions in tests/python/requirements-colcon.txt) in a temporary
# workspace, `colcon build --cargo-args --release` exactly as a ROS user
# would, then checks the install space with ament_index_python
# (tests/packaging): `ros2 run adaptive_los guidance_node` and
# `ros2 launch adaptive_los closed_loop.launch.py` would find their files.
# The workspace's build directory is this checkout's target/, so the build
# reuses the release artifacts of `cargo build --release`.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv/colcon"
REQ="$ROOT/tests/python/requirements-colcon.txt"
log() { printf '[colcon_package] %s\n' "$*" >&2; }

if [[ "${1:-}" == --install-tools ]]; then
  if [[ -x "$VENV/bin/colcon" ]] && sha256sum --status -c "$VENV/.installed" 2>/dev/null; then
    exit 0
  fi
  log "creating $VENV from $(basename "$REQ")"
  rm -rf "$VENV"
  "${PYTHON:-python3}" -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$REQ"
  sha256sum "$REQ" >"$VENV/.installed"
  exit 0
fi

if [[ ! -x "$VENV/bin/colcon" || ! -x "$VENV/bin/cargo-ament-build" ]]; then
  log "$VENV is missing: run tests/colcon_package.sh --install-tools (needs PyPI)"
  exit 1
fi
ws="$(mktemp -d "${TMPDIR:-/tmp}/adaptive_los_ws.XXXXXX")"
trap 'rm -rf "$ws"' EXIT
mkdir -p "$ws/src" "$ws/build"
ln -s "$ROOT" "$ws/src/adaptive_los"
ln -s "$ROOT/target" "$ws/build/adaptive_los"
log "colcon build in $ws"
(
  cd "$ws"
  export PATH="$VENV/bin:$PATH"
  # No ROS installation underneath: nothing to source, nothing to find.
  unset AMENT_PREFIX_PATH COLCON_PREFIX_PATH
  colcon build --packages-select adaptive_los --cargo-args --release
)
AMENT_PREFIX_PATH="$ws/install/adaptive_los" ADAPTIVE_LOS_REPO="$ROOT" \
  "$VENV/bin/python" -m pytest -q -p no:cacheprovider "$ROOT/tests/packaging"
