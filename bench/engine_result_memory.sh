#!/usr/bin/env bash
# Peak memory of the coordinator and of its worker for one task with many typed rows: a stage II run (the
# inhaler stage, 1,000 carriers of 130 um at 30 m/s to 2 s, about 1.8 million collision rows; docs/running.md,
# "Limits"). The two processes are polled every 0.2 s for VmHWM (/proc/PID/status), because /usr/bin/time folds a
# worker's peak into its parent's. Prints both peaks, the rows stored and the worker's peak as the stage
# recorded it (when the stage returned, before the result document was written).
#
#   bash bench/engine_result_memory.sh [DPIFLOW (default build/engine/cli/dpiflow)] [CARRIERS (1000)]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$root/build/engine/cli/dpiflow}
N=${2:-1000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/rows.yaml" <<YAML
campaign: bench-result-memory
store: rows.sqlite
tasks:
  inhaler:
    stage: inhaler
    params:
      carrier: {count: $N, diameter: 130 um}
      inlet_velocity: 30 m/s
YAML
(cd "$work" && exec "$B" -q run rows.yaml -j 1 >run.log 2>&1) &
coord=$!
peak_c=0
peak_w=0
hwm() { awk '/VmHWM/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
while kill -0 "$coord" 2>/dev/null; do
  c=$(hwm "$coord")
  [ "${c:-0}" -gt "$peak_c" ] && peak_c=$c
  for w in $(pgrep -P "$coord" || true); do
    x=$(hwm "$w")
    [ "${x:-0}" -gt "$peak_w" ] && peak_w=$x
  done
  sleep 0.2
done
wait "$coord" || { echo "engine_result_memory.sh: the run failed:"; cat "$work/run.log"; exit 1; }
rows=$("$B" -q sql --store "$work/rows.sqlite" --format csv "SELECT count(*) FROM collision" | tail -1)
rec=$("$B" -q sql --store "$work/rows.sqlite" --format csv \
  "SELECT round(peak_rss_mb) FROM attempt WHERE status = 'ok'" | tail -1)
echo "collision rows stored: $rows"
awk -v c="$peak_c" -v w="$peak_w" -v n="$rows" -v r="$rec" 'BEGIN {
  printf "coordinator peak RSS %.0f MB (%.2f KB per row)\n", c / 1024, c / n
  printf "worker peak RSS %.0f MB (%.2f KB per row); recorded by the stage when it returned: %s MB\n", w / 1024, w / n, r
}'
