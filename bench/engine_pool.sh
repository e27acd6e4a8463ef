#!/usr/bin/env bash
# 10,000 trivial tasks through the worker-pool ("local") executor with -j 2, against GNU make -j2 running the
# same number of one-line shell jobs (shared/bench/engine-peers/Makefile), in the same hyperfine session.
# Target: dpiflow within 1.5x of make.   Usage: bash bench/engine_pool.sh [N]
source "$(dirname "$0")/engine_common.sh"
N=${1:-10000}
noop_workflow "$WORK/pool.yaml" "$N" local
mkdir -p "$WORK/make"
cp "$PEERS/Makefile" "$WORK/make/Makefile"
hyperfine --runs "${RUNS:-3}" --export-json "$WORK/pool.json" \
  --prepare "rm -rf $WORK/bench.sqlite*" \
  -n "dpiflow run -j 2 ($N local tasks)" "$DPIFLOW run $WORK/pool.yaml -j 2 -q" \
  --prepare "rm -rf $WORK/make/out" \
  -n "make -s -j2 N=$N" "make -s -j2 -C $WORK/make N=$N"
d=$(sed -n 's/.*"median": *\([0-9.e+-]*\).*/\1/p' "$WORK/pool.json" | sed -n 1p)
m=$(sed -n 's/.*"median": *\([0-9.e+-]*\).*/\1/p' "$WORK/pool.json" | sed -n 2p)
awk -v d="$d" -v m="$m" -v n="$N" 'BEGIN { printf "median: dpiflow %.2f s, make %.2f s, ratio %.2f (target <= 1.5); %.0f tasks/s\n", d, m, d / m, n / d }'
