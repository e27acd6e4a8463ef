#!/usr/bin/env bash
# Peak RSS of the coordinator for a 100,000-task campaign (inline noop tasks: the coordinator does all the work,
# so this is its whole footprint: the expanded workflow, the DAG, the store connection). Target: < 300 MB.
# Usage: bash bench/engine_memory.sh [N]
source "$(dirname "$0")/engine_common.sh"
N=${1:-100000}
noop_workflow "$WORK/mem.yaml" "$N" inline
rm -rf "$WORK"/bench.sqlite*
/usr/bin/time -v "$DPIFLOW" run "$WORK/mem.yaml" -q 2>"$WORK/time.txt" >/dev/null
grep -E "Maximum resident set size|Elapsed \(wall clock\)" "$WORK/time.txt"
awk '/Maximum resident set size/ { printf "coordinator peak RSS: %.1f MB for '"$N"' tasks (target < 300 MB)\n", $NF / 1024 }' "$WORK/time.txt"
/usr/bin/time -v "$DPIFLOW" run "$WORK/mem.yaml" -q 2>"$WORK/time2.txt" >/dev/null
awk '/Maximum resident set size/ { printf "peak RSS of the no-op resume of the same campaign: %.1f MB\n", $NF / 1024 }' "$WORK/time2.txt"
