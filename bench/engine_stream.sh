#!/usr/bin/env bash
# Streamed rows in bounded memory (issue 22): one task of the synthetic `rows` stage (stages/noop: rows
# shaped like stage II's collision rows, 2 integers, 2 texts, 1 integer and 11 reals, produced through
# StageContext::rows, the path the inhaler stage's collision rows take) with ROWS rows, run by the worker
# pool (-j 1). Measures
#   - the peak RSS of the coordinator and of its worker: both polled every 0.2 s for VmHWM
#     (/proc/PID/status), plus /usr/bin/time -v's maximum over the whole process tree (an upper bound of
#     both: it folds the worker's peak into the coordinator's) and the peak the worker recorded in the attempt;
#   - the coordinator's share of the run (verifying the row file, then ingesting it in one transaction):
#     the run's elapsed time minus the attempt's wall time, and the ingest transaction alone (the
#     coordinator's debug log line "ingested ..."); rows / seconds of each;
#   - `query synthetic_row --format csv` of all the rows into /dev/null: its peak RSS (/usr/bin/time -v) and
#     the rows it wrote.
# The inhaler stage itself cannot be made to log 20 million impacts quickly (hours of device time), hence
# the synthetic stage; the store, worker, spool and ingest code are the same.
#
#   bash bench/engine_stream.sh [DPIFLOW (default build/engine/cli/dpiflow)] [ROWS (20000000)] [STREAM (true)]
# STREAM=false returns the rows as one in-memory table (the path before streaming), for comparison at a
# smaller ROWS.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
B=$(realpath "${1:-$root/build/engine/cli/dpiflow}")
N=${2:-20000000}
STREAM=${3:-true}
[ -x /usr/bin/time ] || { echo "engine_stream.sh: /usr/bin/time is missing (apt-get install -y time)" >&2; exit 2; }
work=$(mktemp -d /tmp/dpiflow-stream-XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "dpiflow: $B ($("$B" --version))"
echo "date: $(date -u '+%Y-%m-%d %H:%M:%S UTC'); machine: $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GB; load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "rows: $N, stream: $STREAM"
cat >"$work/rows.yaml" <<YAML
campaign: bench-stream
store: rows.sqlite
tasks:
  rows:
    stage: rows
    params: {rows: $N, stream: $STREAM}
YAML
(cd "$work" && exec /usr/bin/time -v -o time.txt "$B" --log-level debug run rows.yaml -j 1 >run.log 2>&1) &
tpid=$!
peak_c=0
peak_w=0
hwm() { awk '/VmHWM/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
while kill -0 "$tpid" 2>/dev/null; do
  for c in $(pgrep -P "$tpid" || true); do  # the coordinator (child of time)
    x=$(hwm "$c")
    [ "${x:-0}" -gt "$peak_c" ] && peak_c=$x
    for w in $(pgrep -P "$c" || true); do  # its worker
      y=$(hwm "$w")
      [ "${y:-0}" -gt "$peak_w" ] && peak_w=$y
    done
  done
  sleep 0.2
done
wait "$tpid" || { echo "engine_stream.sh: the run failed:"; tail -20 "$work/run.log"; exit 1; }
elapsed=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s}' "$work/time.txt")
tree_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/time.txt")
q() { "$B" -q sql --store "$work/rows.sqlite" --format csv "$1" | tail -1; }
rows=$(q "SELECT count(*) FROM rows_row")
wall=$(q "SELECT wall_s FROM attempt WHERE status = 'ok'")
rec=$(q "SELECT round(peak_rss_mb) FROM attempt WHERE status = 'ok'")
ingest_s=$(sed -n 's/.*ingested 1 tasks in \([0-9.]*\) s.*/\1/p' "$work/run.log" | tail -1)
echo "rows stored: $rows; store: $(du -m "$work/rows.sqlite" | cut -f1) MB"
awk -v c="$peak_c" -v w="$peak_w" -v t="$tree_kb" -v r="$rec" -v n="$rows" -v e="$elapsed" -v a="$wall" -v i="${ingest_s:-0}" 'BEGIN {
  printf "coordinator peak RSS %.0f MB; worker peak RSS %.0f MB (recorded by the attempt: %s MB); /usr/bin/time -v maximum of the tree %.0f MB\n", c / 1024, w / 1024, r, t / 1024
  printf "run %.1f s, of which the stage (attempt wall) %.1f s; coordinator share %.1f s: %.2f million rows/s\n", e, a, e - a, n / (e - a) / 1e6
  if (i > 0) printf "ingest transaction alone %.1f s: %.2f million rows/s\n", i, n / i / 1e6
}'
/usr/bin/time -v -o "$work/qtime.txt" "$B" -q query synthetic_row --store "$work/rows.sqlite" --all-campaigns \
  --format csv --timeout 0 | wc -l >"$work/qlines"
awk -F': ' -v l="$(cat "$work/qlines")" '/Maximum resident set size/ {m = $2} /Elapsed \(wall clock\)/ {e = $2}
  END {printf "query synthetic_row --format csv: %d lines, peak RSS %.0f MB, %s elapsed\n", l, m / 1024, e}' "$work/qtime.txt"
