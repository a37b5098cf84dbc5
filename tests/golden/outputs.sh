#!/usr/bin/env bash
# Writes the offline outputs that a pure refactoring must leave
# byte-identical, using the `adaptive_los` binary BIN, into OUTDIR:
#
#   tests/golden/outputs.sh target/release/adaptive_los /tmp/out
#
# - section_vi/: `simulate` on the paper's scenario (summary.json, trajectory.csv)
# - autopilot/:  `simulate` on a four-waypoint route with turns, autopilot
#                vessel, surge limits (summary.json, trajectory.csv)
# - compare/:    `compare` on the paper's scenario (comparison.csv)
# - montecarlo/: `montecarlo --runs 50 --seed 3` (runs.csv, summary.json)
#
# Figures are written too but not compared (fonts and anti-aliasing may
# change with the plotting crate). `compare_revisions.sh` runs this for two
# revisions and compares the files. Offline only: nothing here speaks DDS.
set -euo pipefail
bin=$1 out=$2
mkdir -p "$out"
"$bin" simulate --out "$out/section_vi" >/dev/null
"$bin" simulate --out "$out/autopilot" --vessel autopilot \
  --waypoints "0,0;150,0;150,150;300,250" --current-speed 0.8 --current-direction-deg 120 \
  --u-rd-min 0 --u-rd-max 10 --duration 200 >/dev/null
"$bin" compare --out "$out/compare" >/dev/null
"$bin" montecarlo --runs 50 --seed 3 --out "$out/montecarlo" >/dev/null 2>&1
