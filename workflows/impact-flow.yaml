# Does the air flow, not the impact, detach the drug? (docs/results/impact-air-flow.md, "Flow stripping at low velocity" and
# "Stage I air flow"). The reference carrier (100 um, 2,000 drugs, reduced profile, 45 deg) at 1 m/s, where the
# impact itself is too weak to detach anything, in the former default flow (uniform 20 m/s), without flow, and
# with 10x the rolling friction; the reference impact (15 m/s) with the higher rolling friction and without flow;
# the same in the current default, a linear shear layer reaching 20 m/s at 1 mm. Shares the grid's store.
# Run:     dpiflow run workflows/impact-flow.yaml -j 2
# Results: dpiflow query impact -w workflows/impact-flow.yaml --campaign impact-flow \
#            --columns key,velocity_m_s,shear_velocity_m_s,aerosol_fraction,fpf_loaded,rpf_loaded,dpf_loaded
#          (the changed parameter of each row: dpiflow show KEY)
campaign: impact-flow
store: ../results/impact-grid.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      stiffness: reduced
      shear_velocity: 20 m/s
      # the stage defaults before 2026-12-12 (uniform flow), with which the results in docs/results/impact-air-flow.md were made
      flow: uniform
      shear_layer: 100 um
    sweep:
      list:
        - {velocity: 1 m/s, angle: 45 deg}
        - {velocity: 1 m/s, angle: 45 deg, shear_velocity: 0 m/s}
        - {velocity: 1 m/s, angle: 45 deg, carrier.rolling_friction: 0.1, drug.rolling_friction: 0.1, wall.rolling_friction: 0.1}
        - {velocity: 15 m/s, angle: 45 deg, carrier.rolling_friction: 0.1, drug.rolling_friction: 0.1, wall.rolling_friction: 0.1}
        - {velocity: 15 m/s, angle: 45 deg, shear_velocity: 0 m/s}
        # the quickstart's sparse coating (200 drugs) at 1 m/s, normal impact
        - {velocity: 1 m/s, angle: 90 deg, drug_count: 200}
        - {velocity: 1 m/s, angle: 90 deg, drug_count: 200, shear_velocity: 0 m/s}
        - {velocity: 1 m/s, angle: 90 deg, drug_count: 200, carrier.rolling_friction: 0.1, drug.rolling_friction: 0.1, wall.rolling_friction: 0.1}
        # the seed's "uniform shear flow" as a linear layer: 20 m/s reached 1 mm above the wall (shear rate 2e4 1/s)
        - {velocity: 1 m/s, angle: 45 deg, flow: linear_shear, shear_layer: 1 mm}
        - {velocity: 1 m/s, angle: 15 deg, flow: linear_shear, shear_layer: 1 mm}
        - {velocity: 15 m/s, angle: 45 deg, flow: linear_shear, shear_layer: 1 mm}
        - {velocity: 1 m/s, angle: 90 deg, drug_count: 200, flow: linear_shear, shear_layer: 1 mm}
