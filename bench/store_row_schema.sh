#!/usr/bin/env bash
# Where the ingest rate of streamed rows goes (bench/README-engine.md, "Streamed rows"): SQLite's own bulk
# insert of the same rows, without dpiflow's code. Runs one `rows` task of ROWS rows (default 1,000,000), then
# copies its rows inside SQLite (INSERT ... SELECT, one transaction, the store's pragmas) three ways:
#   1. into the same table (64-character text key, index on (key, row), foreign key to task checked per row)
#   2. the same with foreign_keys = OFF
#   3. into a WITHOUT ROWID table clustered on (integer key, row), no separate index
# and prints rows/s of each. Needs the sqlite3 command-line shell.
#
#   bash bench/store_row_schema.sh [DPIFLOW (default build/engine/cli/dpiflow)] [ROWS (1000000)]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
B=$(realpath "${1:-$root/build/engine/cli/dpiflow}")
N=${2:-1000000}
command -v sqlite3 >/dev/null || { echo "store_row_schema.sh: sqlite3 is missing (apt-get install -y sqlite3)" >&2; exit 2; }
work=$(mktemp -d /tmp/dpiflow-schema-XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "date: $(date -u '+%Y-%m-%d %H:%M:%S UTC'); machine: $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg); rows: $N"
printf 'campaign: schema\nstore: rows.sqlite\ntasks:\n  rows:\n    stage: rows\n    params: {rows: %s}\n' "$N" >"$work/rows.yaml"
(cd "$work" && "$B" -q run rows.yaml -j 1 >/dev/null)
cols="carrier, k, t_s, partner, partner_id, region, x_m, y_m, z_m, vn_m_s, vt_m_s, v_m_s, angle_deg, energy_j, energy_normal_j, diameter_um"
pragmas="PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL; PRAGMA cache_size = -16000; PRAGMA wal_autocheckpoint = 4000;"
run() {  # NAME SQL
  rm -f "$work/x.sqlite"*
  cp "$work/rows.sqlite" "$work/x.sqlite"
  local t0 t1
  t0=$(date +%s.%N)
  sqlite3 "$work/x.sqlite" "$pragmas $2" >/dev/null
  t1=$(date +%s.%N)
  awk -v n="$N" -v a="$t0" -v b="$t1" -v w="$1" 'BEGIN {printf "%-55s %6.2f s  %.2f million rows/s\n", w, b - a, n / (b - a) / 1e6}'
}
run "1. same table (text key, index, foreign key on)" \
  "PRAGMA foreign_keys = ON; INSERT INTO rows_row SELECT key, row + $N, $cols FROM rows_row;"
run "2. same table, foreign_keys = OFF" \
  "PRAGMA foreign_keys = OFF; INSERT INTO rows_row SELECT key, row + $N, $cols FROM rows_row;"
run "3. WITHOUT ROWID, (integer key, row) primary key" \
  "CREATE TABLE r2 (key INTEGER, row INTEGER, $cols, PRIMARY KEY (key, row)) WITHOUT ROWID; INSERT INTO r2 SELECT 7, row, $cols FROM rows_row;"
