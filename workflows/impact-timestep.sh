#!/usr/bin/env bash
# The table of docs/impact.md, "Time step", as Markdown, from the store of workflows/impact-timestep.yaml:
#
#   workflows/impact-timestep.sh [DPIFLOW (default ./build/engine/cli/dpiflow)] [WORKFLOW (default workflows/impact-timestep.yaml)]
#
# Per time step used: the runs stored, the means over the orientations (and their standard deviation) of
# FPF_loaded, RPF_loaded, DPF_loaded and the aerosol's FPF, the end time, the steps, the CPU microseconds per
# step, the median CPU seconds of an impact, and that median against the derived step's (the smallest dt_s is not the derived one: the
# derived step is the one between 1.2 and 1.4 ns). Read-only: it works while the campaign runs.
set -euo pipefail
export LC_ALL=C
B=${1:-./build/engine/cli/dpiflow}
WF=${2:-workflows/impact-timestep.yaml}
sql() { "$B" -q sql -w "$WF" --format csv "$1" | tail -n +2 | tr -d '\r' | sed -e 's/^"\(.*\)"$/\1/'; }
CAMPAIGN=$(sed -n 's/^campaign: *//p' "$WF" | head -1)
IN="key IN (SELECT key FROM campaign_task WHERE campaign = '$CAMPAIGN')"
# the median CPU seconds per step: the middle row (lower middle for an even count) of each group
median() {
  sql "SELECT cpu_s FROM impact WHERE $IN AND round(dt_s * 1e12) = $1 ORDER BY cpu_s" |
    awk '{a[NR] = $1} END {if (NR) printf "%.1f", a[int((NR + 1) / 2)]}'
}
ref=$(sql "SELECT DISTINCT round(dt_s * 1e12) FROM impact WHERE $IN AND dt_s > 1.2e-9 AND dt_s < 1.4e-9" | head -1)
ref_cpu=$([ -n "$ref" ] && median "$ref" || true)
echo "| dt ns | runs | FPF_loaded | RPF_loaded | DPF_loaded | FPF aerosol | end ms | steps | CPU us / step | CPU s (median) | CPU / derived |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for ps in $(sql "SELECT DISTINCT round(dt_s * 1e12) FROM impact WHERE $IN ORDER BY 1"); do
  cpu=$(median "$ps")
  ratio=$([ -n "$ref_cpu" ] && awk -v a="$cpu" -v b="$ref_cpu" 'BEGIN {printf "%.2f", a / b}' || echo "-")
  sql "SELECT printf('| %.2f | %d | %.3f ± %.3f | %.3f ± %.3f | %.3f ± %.3f | %.3f ± %.3f | %.3f | %d | %.0f | $cpu | $ratio |',
      avg(dt_s) * 1e9, count(*),
      avg(fpf_loaded), sqrt(max(avg(fpf_loaded * fpf_loaded) - avg(fpf_loaded) * avg(fpf_loaded), 0)),
      avg(rpf_loaded), sqrt(max(avg(rpf_loaded * rpf_loaded) - avg(rpf_loaded) * avg(rpf_loaded), 0)),
      avg(dpf_loaded), sqrt(max(avg(dpf_loaded * dpf_loaded) - avg(dpf_loaded) * avg(dpf_loaded), 0)),
      avg(fpf_aerosol), sqrt(max(avg(fpf_aerosol * fpf_aerosol) - avg(fpf_aerosol) * avg(fpf_aerosol), 0)),
      avg(end_time_s) * 1e3, CAST(avg(steps) AS INTEGER), 1e6 * avg(cpu_s / steps)) AS row
    FROM impact WHERE $IN AND round(dt_s * 1e12) = $ps"
done
