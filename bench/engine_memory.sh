#!/usr/bin/env bash
# Peak RSS of the coordinator for 100,000-task campaigns. Target: < 300 MB.
#  1. `dpiflow run` of 100,000 inline noop tasks: the coordinator does all the work (expanded workflow, DAG,
#     store writes, the tasks themselves), so this is its whole footprint during a run; then the no-op resume.
#  2. `dpiflow plan` of a 100,000-task grid of the real impact stage (30 parameters per task, plus the coating
#     prerequisite it derives: one per carrier diameter): what a coordinator holds for realistic parameters
#     (validation, expansion, keys, the cache query), without running DEM.
# Usage: bash bench/engine_memory.sh [N]   (N = 100000; the impact grid is 10 diameters x 100 velocities x N/1000)
source "$(dirname "$0")/engine_common.sh"
N=${1:-100000}
noop_workflow "$WORK/mem.yaml" "$N" inline
rm -rf "$WORK"/bench.sqlite*
/usr/bin/time -v "$DPIFLOW" run "$WORK/mem.yaml" -q 2>"$WORK/time.txt" >/dev/null
grep -E "Maximum resident set size|Elapsed \(wall clock\)" "$WORK/time.txt"
awk '/Maximum resident set size/ { printf "run of '"$N"' inline noop tasks: coordinator peak RSS %.1f MB (target < 300 MB)\n", $NF / 1024 }' "$WORK/time.txt"
/usr/bin/time -v "$DPIFLOW" run "$WORK/mem.yaml" -q 2>"$WORK/time2.txt" >/dev/null
awk '/Maximum resident set size/ { printf "no-op resume of the same campaign: peak RSS %.1f MB\n", $NF / 1024 }' "$WORK/time2.txt"

A=$((N / 1000))
{
  echo "campaign: bench-impact-$N"
  echo "store: impact.sqlite"
  echo "tasks:"
  echo "  impact:"
  echo "    stage: impact"
  echo "    params: {drug_fraction_scale: 0.01}"
  echo "    sweep:"
  echo "      carrier.diameter: [$(seq -s, 60 10 150 | sed 's/,/ um, /g') um]"
  echo "      velocity: [$(seq -s, 1 100 | sed 's/,/ m\/s, /g') m/s]"
  echo "      angle: [$(seq -s, 1 "$A" | awk -v a="$A" -F, '{ for (i = 1; i <= NF; i++) printf "%s%.6g deg", (i > 1 ? ", " : ""), 1 + 88 * (i - 1) / (a > 1 ? a - 1 : 1) }')]"
} >"$WORK/impact.yaml"
/usr/bin/time -v "$DPIFLOW" plan "$WORK/impact.yaml" 2>"$WORK/time3.txt" | tail -2
grep -E "Elapsed \(wall clock\)" "$WORK/time3.txt"
awk '/Maximum resident set size/ { printf "plan of a '"$N"'-task impact grid: peak RSS %.1f MB (target < 300 MB)\n", $NF / 1024 }' "$WORK/time3.txt"
