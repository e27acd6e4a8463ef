#!/bin/sh
# The mechanism measurements quoted in docs/results/inhaler-paper-findings.md ("Mechanisms tried").
# Every block is one `inhaler_run --stats` run (1,000 carriers of 100 um, seed 1, end 1.5 s unless named),
# printed after a line "== <options>". About 3 min CPU in all; run it niced on a shared machine:
#   bench/inhaler_mechanisms.sh [build-dir]      (default build-inh)
set -e
B="${1:-build-inh}/bench/inhaler_run"
run() {
  echo "== $*"
  nice "$B" --stats "$@" | sed -n '1,6p'
}
# (a) lone carriers (no carrier-carrier collisions): carrier-device impacts per carrier against V
for v in 30 40 50; do run --velocity "$v" --no-pairs; done
# (a) is it rebound chatter? a stricter impact threshold v_min (approaches below it are enduring contacts)
for vm in 1 2; do
  for v in 30 50; do run --velocity "$v" --no-pairs --params "{\"collision\": {\"v_min\": $vm}}"; done
done
# (a) a Reynolds-dependent end-wall layer, delta ~ V^-1/2 (laminar Bodewadt layer), emulated per velocity
# from the default 0.25 mm at 40 m/s
run --velocity 30 --no-pairs --params '{"flow": {"end_wall_layer": 0.289e-3}}'
run --velocity 50 --no-pairs --params '{"flow": {"end_wall_layer": 0.224e-3}}'
# (c) the previous release schedule (0.2 s) against the capsule emptying time (default, 0.85 s at 40 m/s)
run --velocity 40 --params '{"injection": {"duration": 0.2}}'
run --velocity 40
# (b) loading: 50 carriers (dilute) against 1,000 (above) and 2,000 (tests/inhaler/slow_device.cpp)
run --velocity 40 --carriers 50
