#!/usr/bin/env bash
# The tables of docs/results/paper-campaign.md, printed as Markdown from the store of workflows/paper.yaml:
#
#   workflows/paper-tables.sh [DPIFLOW (default ./build/engine/cli/dpiflow)] [WORKFLOW (default workflows/paper.yaml)]
#
# Per carrier size, the stage I grid (means over the orientations) of FPF_loaded and of RPF / DPF; the surfaces'
# fit diagnostics; the dispersion table (paper Eq. 6); stage II per size and flow rate (wall impacts per
# carrier, carriers retained); the cost per stage and per impact velocity; the campaign's span. Read-only: it
# works while the campaign runs and prints what is stored so far.
set -euo pipefail
export LC_ALL=C
B=${1:-./build/engine/cli/dpiflow}
WF=${2:-workflows/paper.yaml}
sql() { "$B" -q sql -w "$WF" --format csv "$1" | tail -n +2 | tr -d '\r' | sed -e 's/^"\(.*\)"$/\1/' -e 's/""/"/g'; }
# the campaign's keys (the store may hold other campaigns' tasks)
CAMPAIGN=$(sed -n 's/^campaign: *//p' "$WF" | head -1)
IN_CAMPAIGN="key IN (SELECT key FROM campaign_task WHERE campaign = '$CAMPAIGN')"
sizes=$(sql "SELECT DISTINCT CAST(round(carrier_diameter_um) AS INTEGER) FROM impact WHERE $IN_CAMPAIGN ORDER BY 1")

for d in $sizes; do
  n=$(sql "SELECT count(*) FROM impact WHERE $IN_CAMPAIGN AND round(carrier_diameter_um) = $d")
  echo "### ${d} um carrier: stage I grid ($n impacts, means over the orientations)"
  echo
  angles=$(sql "SELECT DISTINCT printf('%g', round(angle_deg, 3)) FROM impact WHERE $IN_CAMPAIGN AND round(carrier_diameter_um) = $d
    ORDER BY 1")
  header="|"
  rule="|---|"
  for a in $angles; do
    header="$header $a deg |"
    rule="$rule---|"
  done
  echo "| FPF_loaded $header"
  echo "$rule"
  sql "SELECT '| ' || printf('%g', v) || ' m/s | ' || group_concat(printf('%.3f', f), ' | ') || ' |' AS row FROM (
    SELECT velocity_m_s v, angle_deg, avg(fpf_loaded) f FROM impact WHERE $IN_CAMPAIGN
    AND round(carrier_diameter_um) = $d GROUP BY 1, 2 ORDER BY 1, 2) GROUP BY v ORDER BY v"
  echo
  echo "| RPF / DPF $header"
  echo "$rule"
  sql "SELECT '| ' || printf('%g', v) || ' m/s | ' || group_concat(printf('%.3f / %.3f', r, p), ' | ') || ' |' AS row
    FROM (SELECT velocity_m_s v, angle_deg, avg(rpf_loaded) r, avg(dpf_loaded) p FROM impact WHERE $IN_CAMPAIGN
    AND round(carrier_diameter_um) = $d GROUP BY 1, 2 ORDER BY 1, 2) GROUP BY v ORDER BY v"
  echo
  echo "| aerosol fraction / FPF of the aerosol $header"
  echo "$rule"
  sql "SELECT '| ' || printf('%g', v) || ' m/s | ' || group_concat(printf('%.3f / %.3f', a, f), ' | ') || ' |' AS row
    FROM (SELECT velocity_m_s v, angle_deg, avg(aerosol_fraction) a, avg(fpf_aerosol) f FROM impact
    WHERE $IN_CAMPAIGN AND round(carrier_diameter_um) = $d GROUP BY 1, 2 ORDER BY 1, 2) GROUP BY v ORDER BY v"
  echo
done

echo "### Surfaces (fit diagnostics)"
echo
echo "| carrier | response | n | R^2 | CV RMSE | condition number | release threshold |"
echo "|---|---|---|---|---|---|---|"
sql "SELECT printf('| %g um | %s | %d | %.3f | %.3f | %.1f | %g m/s |', carrier_diameter_um, response, n, r2,
  cv_rmse, cond, threshold_velocity_m_s) AS row FROM surface WHERE $IN_CAMPAIGN ORDER BY carrier_diameter_um, response"
echo

echo "### Dispersion (paper Eq. 6; 95% bootstrap intervals over carriers and stage I replicates)"
echo
echo "| carrier | flow rate | FPF_loaded (95% CI) | FPF_emitted (95% CI) | device deposition | on carriers at exit | retained in the device | collisions / carrier | evaluated outside the grid |"
echo "|---|---|---|---|---|---|---|---|---|"
sql "SELECT printf('| %g um | %g L/min (%g m/s) | %.3f (%.3f-%.3f) | %.3f (%.3f-%.3f) | %.3f | %.3f | %.3f | %.1f | %.0f%% |',
  carrier_diameter_um, flow_rate_l_min, inlet_velocity_m_s, fpf_loaded, fpf_loaded_lo, fpf_loaded_hi,
  fpf_emitted, fpf_emitted_lo, fpf_emitted_hi, device_deposition, on_carriers_exit, on_carriers_retained,
  1.0 * n_collisions / n_carriers, 100.0 * n_out_of_domain / max(n_collisions, 1)) AS row FROM dispersion
  WHERE $IN_CAMPAIGN ORDER BY carrier_diameter_um, flow_rate_l_min"
echo

echo "Least-squares line FPF_emitted = a + b FPF_loaded through the dispersion rows (all sizes, then per size):"
echo
sql "WITH d AS (SELECT 'all' g, -1 k, fpf_loaded x, fpf_emitted y FROM dispersion WHERE $IN_CAMPAIGN UNION ALL
  SELECT printf('%g um', carrier_diameter_um), carrier_diameter_um, fpf_loaded, fpf_emitted FROM dispersion WHERE $IN_CAMPAIGN),
  m AS (SELECT g, min(k) k, count(*) n, avg(x) mx, avg(y) my FROM d GROUP BY g),
  s AS (SELECT d.g, m.k, n, mx, my, sum((x - mx) * (y - my)) sxy, sum((x - mx) * (x - mx)) sxx,
  sum((y - my) * (y - my)) syy FROM d JOIN m USING (g) GROUP BY d.g)
  SELECT CASE WHEN n >= 3 AND sxx > 0 THEN printf('- %s: n = %d, b = %.3f, a = %.3f, R^2 = %.3f', g, n, sxy / sxx,
  my - sxy / sxx * mx, sxy * sxy / (sxx * syy)) ELSE printf('- %s: n = %d, no line', g, n) END AS row FROM s
  ORDER BY k"
echo

echo "### Stage II per carrier size and flow rate"
echo
echo "| carrier | flow rate | carriers | wall impacts / carrier | carrier-carrier impacts / carrier | retained at end_time | mean exit time of those that left |"
echo "|---|---|---|---|---|---|---|"
sql "SELECT printf('| %g um | %g L/min | %d | %.1f | %.1f | %d | %s |', carrier_diameter_um, flow_rate_l_min,
  count(*), avg(n_wall_impacts), avg(n_carrier_impacts), sum(retained),
  CASE WHEN sum(retained = 0) > 0 THEN printf('%.2f s', avg(CASE WHEN retained = 0 THEN exit_time_s END))
  ELSE '-' END) AS row FROM carrier_exit
  WHERE $IN_CAMPAIGN GROUP BY carrier_diameter_um, flow_rate_l_min ORDER BY carrier_diameter_um, flow_rate_l_min"
echo

echo "### Cost: CPU seconds of the ok attempts"
echo
echo "| stage | tasks | CPU s total | CPU s mean | CPU s max |"
echo "|---|---|---|---|---|"
sql "SELECT printf('| %s | %d | %.0f | %.1f | %.1f |', t.stage, count(*), sum(a.cpu_s), avg(a.cpu_s), max(a.cpu_s)) AS row
  FROM result r JOIN attempt a ON a.id = r.attempt JOIN task t ON t.key = r.key WHERE r.$IN_CAMPAIGN
  GROUP BY t.stage ORDER BY min(a.start)"
echo
echo "| carrier | impact CPU s mean by velocity (count) |"
echo "|---|---|"
sql "SELECT '| ' || printf('%g', d) || ' um | ' || group_concat(printf('%g m/s: %.1f (%d)', v, c, n), ' · ') || ' |' AS row
  FROM (SELECT round(json_extract(t.params, '$.carrier.diameter') * 1e6) d, json_extract(t.params, '$.velocity') v,
  avg(a.cpu_s) c, count(*) n FROM result r JOIN attempt a ON a.id = r.attempt JOIN task t ON t.key = r.key
  WHERE r.$IN_CAMPAIGN AND t.stage = 'impact' GROUP BY 1, 2 ORDER BY 1, 2) GROUP BY d ORDER BY d"
echo
sql "SELECT printf('Stored results: %d; their attempts span %s to %s UTC; CPU %.2f hours in all.', count(*),
  datetime(min(a.start), 'unixepoch'), datetime(max(a.\"end\"), 'unixepoch'), sum(a.cpu_s) / 3600) AS row
  FROM result r JOIN attempt a ON a.id = r.attempt WHERE r.$IN_CAMPAIGN"
