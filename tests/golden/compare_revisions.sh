#!/usr/bin/env bash
# Checks that two revisions write byte-identical offline outputs (the
# promise of a pure refactoring):
#
#   tests/golden/compare_revisions.sh BASE [HEAD]     # HEAD default: the work tree
#
# Builds `adaptive_los` at each revision (BASE in a temporary git worktree,
# its own target dir under target/golden/), runs tests/golden/outputs.sh
# with both, and compares every .csv and .json file with cmp. Exits 0 when
# all are identical. Takes a few minutes (two release builds). Offline only.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
base=${1:?usage: compare_revisions.sh BASE [HEAD]}
head=${2:-}
work="$root/target/golden"
mkdir -p "$work"

build_at() { # REV DIR -> prints the binary path
  local rev=$1 dir=$2
  rm -rf "$dir"
  git -C "$root" worktree add --detach -f "$dir" "$rev" >/dev/null 2>&1
  (cd "$dir" && CARGO_TARGET_DIR="$dir/target" cargo build --release --quiet --bin adaptive_los >&2)
  echo "$dir/target/release/adaptive_los"
}

base_bin=$(build_at "$base" "$work/base")
if [[ -n "$head" ]]; then
  head_bin=$(build_at "$head" "$work/head")
else
  (cd "$root" && cargo build --release --quiet --bin adaptive_los >&2)
  head_bin="$root/target/release/adaptive_los"
fi
rm -rf "$work/out_base" "$work/out_head"
"$root/tests/golden/outputs.sh" "$base_bin" "$work/out_base"
"$root/tests/golden/outputs.sh" "$head_bin" "$work/out_head"

status=0
while IFS= read -r f; do
  rel=${f#"$work/out_base/"}
  if cmp -s "$f" "$work/out_head/$rel"; then
    echo "identical  $rel ($(wc -c <"$f") bytes)"
  else
    echo "DIFFERENT  $rel"
    status=1
  fi
done < <(find "$work/out_base" -type f \( -name '*.csv' -o -name '*.json' \) | sort)
git -C "$root" worktree remove --force "$work/base" >/dev/null 2>&1 || true
[[ -z "$head" ]] || git -C "$root" worktree remove --force "$work/head" >/dev/null 2>&1 || true
exit $status
