#!/usr/bin/env bash
# Where the CPU time of N command tasks (-j 2) goes: perf samples per process (the coordinator `dpiflow`,
# the workers `exe`, the programs `ok.sh`) as ms of CPU per task, and the coordinator's system calls per task
# (strace -c, coordinator only). Needs perf and strace.   Usage: bash bench/engine_command_profile.sh [N]
source "$(dirname "$0")/engine_common.sh"
N=${1:-1000}
cat >"$WORK/ok.sh" <<'SH'
#!/bin/sh
while read -r _; do :; done
echo '{"ok": 1}'
SH
chmod +x "$WORK/ok.sh"
{
  echo "campaign: bench-command-$N"
  echo "store: profile.sqlite"
  echo "tasks:"
  echo "  t:"
  echo "    stage: command"
  echo "    executor: local"
  echo "    params: {command: [$WORK/ok.sh]}"
  echo "    sweep:"
  printf "      x: ["
  seq -s, 1 "$N" | tr -d '\n'
  echo "]"
} >"$WORK/profile.yaml"
rm -rf "$WORK"/profile.sqlite*
perf record -q -F 2000 -o "$WORK/perf.data" "$DPIFLOW" run "$WORK/profile.yaml" -j 2 -q >/dev/null
echo "CPU per task by process (perf, 2000 samples/s):"
perf report -i "$WORK/perf.data" --no-children --sort comm --stdio -n -g none 2>/dev/null | grep '%' |
  awk -v n="$N" '{ printf "  %-8s %6d samples  %.2f ms/task\n", $3, $2, $2 / 2000 / n * 1000 }'
rm -rf "$WORK"/profile.sqlite*
strace -c -o "$WORK/strace.txt" "$DPIFLOW" run "$WORK/profile.yaml" -j 2 -q >/dev/null
echo "coordinator system calls per task (strace -c, >= 0.5 per task):"
awk -v n="$N" '$4 ~ /^[0-9]+$/ && $NF ~ /^[a-z_0-9]+$/ && $4 / n >= 0.5 { printf "  %-12s %5.1f\n", $NF, $4 / n }' \
  "$WORK/strace.txt"
