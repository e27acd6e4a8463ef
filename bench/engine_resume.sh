#!/usr/bin/env bash
# `plan` and a no-op resume (`run` with everything cached) of a fully cached 10,000-task campaign.
# Target: < 0.5 s each.   Usage: bash bench/engine_resume.sh [N]
source "$(dirname "$0")/engine_common.sh"
N=${1:-10000}
noop_workflow "$WORK/resume.yaml" "$N" inline
rm -rf "$WORK"/bench.sqlite*
"$DPIFLOW" run "$WORK/resume.yaml" -q >/dev/null
hyperfine --warmup 1 --runs "${RUNS:-10}" --export-json "$WORK/resume.json" \
  -n "dpiflow plan ($N cached)" "$DPIFLOW plan $WORK/resume.yaml" \
  -n "dpiflow run, no-op resume ($N cached)" "$DPIFLOW run $WORK/resume.yaml -q"
sed -n 's/.*"median": *\([0-9.e+-]*\).*/\1/p' "$WORK/resume.json" |
  awk 'NR == 1 { p = $1 } NR == 2 { r = $1 } END { printf "median: plan %.3f s, no-op resume %.3f s (target < 0.5 s)\n", p, r }'
