# The 130 um carriers of workflows/paper.yaml stay in the device: 996-1,000 of 1,000 are still inside at its
# end_time of 2 s (docs/results/paper-campaign.md). This campaign asks what that does to the join: the same stage I
# impacts and surface (cached in the paper campaign's store, so nothing of stage I is recomputed), stage II run
# to 6 s instead of 2 s, and the join; plus one stage II run without carrier-carrier collisions (lone carriers,
# 30 m/s, 2 s), which says whether the carriers hold each other in the chamber or the flow holds each one, and
# the same for 100 um carriers as the control.
# Only 30 m/s: the collision log grows with the time the carriers stay, and stage II results travel to the store
# as one document held in memory (about 1 KB per collision row in the coordinator, docs/running.md), so 40 and
# 50 m/s to 6 s (about 12 and 20 million rows) do not fit in 24 GB; 30 m/s logs 7.2 million.
# Run:  dpiflow run workflows/paper-130um-end-time.yaml -j 1      (about 5 CPU-minutes, all of it stage II)
# Results: docs/results/paper-campaign.md, "The 130 um carriers stay in the device".
campaign: aerolizer-paper-130um-end-time
store: ../results/paper.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 130 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      stiffness: reduced
    sweep:
      velocity: [1 m/s, 2 m/s, 5 m/s, 10 m/s, 15 m/s, 20 m/s]
      angle: [15 deg, 30 deg, 45 deg, 60 deg, 75 deg, 90 deg]
      orientation: [0, 1, 2, 3]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
  inhaler:
    stage: inhaler
    params:
      carrier: {count: 1000, diameter: 130 um}
      end_time: 6 s
      inlet_velocity: 30 m/s
  inhaler_lone:
    stage: inhaler
    params:
      carrier: {count: 1000, diameter: 130 um}
      collision: {carrier_carrier: false}
      inlet_velocity: 30 m/s
  inhaler_lone_100um:
    stage: inhaler
    params:
      carrier: {count: 1000, diameter: 100 um}
      collision: {carrier_carrier: false}
      inlet_velocity: 30 m/s
  dispersion:
    stage: dispersion
    needs: [inhaler, surface]
    match: carrier.diameter
