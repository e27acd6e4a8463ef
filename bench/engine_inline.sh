#!/usr/bin/env bash
# 10,000 tasks through the in-process ("inline") noop stage, end to end: validation, expansion, store writes
# (one attempt row + result per task). Target: >= 10,000 tasks/s.   Usage: bash bench/engine_inline.sh [N]
source "$(dirname "$0")/engine_common.sh"
N=${1:-10000}
noop_workflow "$WORK/inline.yaml" "$N" inline
hyperfine --runs "${RUNS:-5}" --export-json "$WORK/inline.json" \
  --prepare "rm -rf $WORK/bench.sqlite*" \
  -n "dpiflow run ($N inline tasks)" "$DPIFLOW run $WORK/inline.yaml -q"
d=$(median_of "$WORK/inline.json")
awk -v d="$d" -v n="$N" 'BEGIN { printf "median: %.3f s, %.0f tasks/s end to end (target >= 10000)\n", d, n / d }'
