#!/usr/bin/env bash
# N `command` tasks (one child process per task: a shell script that reads its input document and prints
# {"ok": 1}) with -j 2, against GNU make -j2 running N one-line recipes (shared/bench/engine-peers/Makefile),
# in the same hyperfine session. Target: dpiflow within 1.5x of make.   Usage: bash bench/engine_command.sh [N]
source "$(dirname "$0")/engine_common.sh"
N=${1:-3000}
# The program: sh builtins only, so that each task starts one process, as each of make's recipes does.
cat >"$WORK/ok.sh" <<'SH'
#!/bin/sh
while read -r _; do :; done
echo '{"ok": 1}'
SH
chmod +x "$WORK/ok.sh"
{
  echo "campaign: bench-command-$N"
  echo "store: command.sqlite"
  echo "tasks:"
  echo "  t:"
  echo "    stage: command"
  echo "    executor: local"
  echo "    params: {command: [$WORK/ok.sh]}"
  echo "    sweep:"
  printf "      x: ["
  seq -s, 1 "$N" | tr -d '\n'
  echo "]"
} >"$WORK/command.yaml"
mkdir -p "$WORK/make"
cp "$PEERS/Makefile" "$WORK/make/Makefile"
hyperfine --runs "${RUNS:-3}" --export-json "$WORK/command.json" \
  --prepare "rm -rf $WORK/command.sqlite*" \
  -n "dpiflow run -j 2 ($N command tasks)" "$DPIFLOW run $WORK/command.yaml -j 2 -q" \
  --prepare "rm -rf $WORK/make/out" \
  -n "make -s -j2 N=$N" "make -s -j2 -C $WORK/make N=$N"
d=$(sed -n 's/.*"median": *\([0-9.e+-]*\).*/\1/p' "$WORK/command.json" | sed -n 1p)
m=$(sed -n 's/.*"median": *\([0-9.e+-]*\).*/\1/p' "$WORK/command.json" | sed -n 2p)
cpu() { sed -n "s/.*\"$1\": *\([0-9.e+-]*\).*/\1/p" "$WORK/command.json" | sed -n "$2p"; }
awk -v d="$d" -v m="$m" -v n="$N" 'BEGIN { printf "median: dpiflow %.2f s, make %.2f s, ratio %.2f (target <= 1.5); %.2f ms vs %.2f ms per task\n", d, m, d / m, 1000 * d / n, 1000 * m / n }'
awk -v du="$(cpu user 1)" -v ds="$(cpu system 1)" -v mu="$(cpu user 2)" -v ms="$(cpu system 2)" -v n="$N" \
  'BEGIN { printf "CPU (user + sys, mean): dpiflow %.2f s = %.2f ms per task, make %.2f s = %.2f ms per task\n", du + ds, 1000 * (du + ds) / n, mu + ms, 1000 * (mu + ms) / n }'
