#!/usr/bin/env bash
# The paper's reference impact (issue 3): 100 um lactose carrier coated with 2,000 mannitol drugs (2 um),
# 15 m/s at 45 deg, shear flow 20 m/s, orientation 0, run to the end criterion on one core. Targets: < 15 s
# with the reduced-modulus profile (E = 1e8 Pa), < 90 s with the physical modulus.
#
#   bench/impact_reference.sh [BUILD_DIR (default build)] [reduced|physical|both (default both)] [REPEATS (3)] [DT]
#                             [DT_FACTOR]
#
# DT (e.g. "2.1 ns") fixes the time step instead of the derived one; DT = launch derives it once, at the impact
# speed (dt_rule: launch), instead of after every step (adaptive, the default; docs/impact.md, "Time step");
# DT = adaptive or "" keeps the default. DT_FACTOR (e.g. 0.2) sets dt_factor, the step's cap as a fraction of
# the Rayleigh time (default 0.1; docs/results/impact-dt-factor.md).
#
# Runs a one-impact workflow with `dpiflow run -j 1` in a fresh store per repeat (so the coating prerequisite is
# also run; its time is reported apart) and prints, from the store's attempt table, the wall and CPU seconds
# of the coating and of the impact task, the impact's steps, end reason and fractions, then the median impact
# CPU seconds. A guard stop (e.g. a drug pinched between carrier and wall) is printed as the failed attempt's
# error.
set -euo pipefail
build=${1:-build}
profiles=${2:-both}
repeats=${3:-3}
dt=${4:-}
factor=${5:-}
[ "$profiles" = both ] && profiles="reduced physical"
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/$build/engine/cli/dpiflow"
[ -x "$bin" ] || bin="$root/$build/dpiflow"
[ -x "$bin" ] || { echo "impact_reference.sh: no dpiflow binary under $build (cmake --build $build --target dpiflow)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "date $(date -u '+%Y-%m-%d %H:%M UTC'), $(uptime | sed 's/.*load/load/')"
for prof in $profiles; do
  cpus=()
  for r in $(seq 1 "$repeats"); do
    dir="$tmp/$prof-$r"
    mkdir -p "$dir"
    cat >"$dir/ref.yaml" <<YAML
campaign: impact-reference-$prof
store: ref.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 15 m/s
      angle: 45 deg
      orientation: 0
      stiffness: $prof
YAML
    if [ "$dt" = launch ] || [ "$dt" = adaptive ]; then
      echo "      dt_rule: $dt" >>"$dir/ref.yaml"
    elif [ -n "$dt" ]; then
      echo "      dt: $dt" >>"$dir/ref.yaml"
    fi
    if [ -n "$factor" ]; then echo "      dt_factor: $factor" >>"$dir/ref.yaml"; fi
    (cd "$dir" && "$bin" -q run ref.yaml -j 1 >run.log 2>&1) || true
    line=$("$bin" -q sql --store "$dir/ref.sqlite" --format csv \
      "SELECT t.stage, a.status, a.wall_s, a.cpu_s, replace(substr(a.error, 1, 300), char(10), ' ')
         FROM attempt a JOIN task t ON t.key = a.key ORDER BY a.id" 2>&1 || true)
    echo "[$prof run $r]"
    echo "$line" | sed 's/^/  /'
    "$bin" -q query impact --store "$dir/ref.sqlite" --format csv \
      --columns steps,dt_s,dt_min_s,dt_max_s,end_time_s,end_reason,aerosol_fraction,fpf_aerosol,fpf_loaded,embedded_count \
      2>/dev/null | sed 's/^/  /' || true
    cpu=$(echo "$line" | awk -F, '$1 == "impact" && $2 == "ok" {print $4}' | tail -1)
    [ -n "$cpu" ] && cpus+=("$cpu")
  done
  if [ ${#cpus[@]} -gt 0 ]; then
    printf '%s\n' "${cpus[@]}" | sort -g | awk -v p="$prof" '{a[NR] = $1} END {
      printf "%s: impact CPU seconds median %.2f of %d finished runs\n", p, a[int((NR + 1) / 2)], NR}'
  else
    echo "$prof: no impact run finished (see the errors above)"
  fi
done
