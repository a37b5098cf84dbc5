# Sourced by tests/run_all.sh, tests/soak.sh and bench/netns.sh: the one
# recipe for running DDS here. `enter_private_net SCRIPT ARGS...`
# re-executes SCRIPT in a fresh private network namespace that has only a
# loopback interface (multicast on, 224.0.0.0/4 routed to lo), so no DDS
# traffic can leave the machine: as root `unshare --net`, otherwise
# `unshare --user --map-root-user --net`. With PRIVATE_NET_INSIDE=1 already
# set it does not nest; it only checks that lo is the only interface.

enter_private_net() {
  local self=$1
  shift
  if [[ "${PRIVATE_NET_INSIDE:-}" == 1 ]]; then
    local others
    others="$(ip -o link show | awk -F': ' '{print $2}' | sed 's/@.*//' | grep -vx lo || true)"
    if [[ -n "$others" ]]; then
      echo "PRIVATE_NET_INSIDE=1 but interfaces other than lo exist: $others; refusing to run DDS" >&2
      exit 2
    fi
    return 0
  fi
  for tool in unshare ip; do
    command -v "$tool" >/dev/null || { echo "needs '$tool' (util-linux / iproute2)" >&2; exit 2; }
  done
  local ns
  if [[ "$(id -u)" -eq 0 ]]; then ns=(unshare --net); else ns=(unshare --user --map-root-user --net); fi
  exec "${ns[@]}" -- bash -c '
    set -e
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
    export PRIVATE_NET_INSIDE=1
    exec "$@"
  ' private-net "$self" "$@"
}
