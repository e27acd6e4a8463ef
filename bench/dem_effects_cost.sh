#!/usr/bin/env bash
# Effects on demand (issue 3): instructions of a contact-only scene (hertz + damping + mindlin) in the normal
# build against a build where the other effects do not exist (-DDPIFLOW_DEM_ONLY_CONTACT), counted by
# callgrind inside System::run only (setup excluded). Must agree within 2%.
#
#   bench/dem_effects_cost.sh [BUILD_DIR (default build)] [STEPS (default 400)]
#
# Builds the two targets (dem_effects_cost, dem_effects_cost_only_contact) if needed, from the repo root.
set -euo pipefail
build=${1:-build}
steps=${2:-400}
cd "$(dirname "$0")/.."
cmake --build "$build" --target dem_effects_cost dem_effects_cost_only_contact -j"${JOBS:-2}" >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() {  # $1 = executable; prints the instructions collected inside System::run
  valgrind --tool=callgrind --toggle-collect='dpiflow::dem::System::run*' \
    --callgrind-out-file="$tmp/$(basename "$1").out" "$1" "$steps" >"$tmp/$(basename "$1").log" 2>&1
  grep -m1 '^summary:' "$tmp/$(basename "$1").out" | awk '{print $2}'
}
normal=$(count "$build/bench/dem_effects_cost")
only=$(count "$build/bench/dem_effects_cost_only_contact")
ps=$((1000 * steps))
awk -v n="$normal" -v o="$only" -v ps="$ps" 'BEGIN {
  printf "normal build       : %d instructions in System::run (%.1f per particle-step)\n", n, n / ps
  printf "contact-only build : %d instructions in System::run (%.1f per particle-step)\n", o, o / ps
  r = n / o
  printf "ratio normal / contact-only: %.4f (%+.2f%%) -> %s\n", r, 100 * (r - 1), (r > 0.98 && r < 1.02) ? "within 2%" : "NOT within 2%"
}'
