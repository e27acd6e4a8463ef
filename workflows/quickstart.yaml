# The whole pipeline on a small grid, in a few minutes on a 2-core laptop (README command 1):
#   impact grid (one carrier size, 4 velocities x 3 angles, reduced drug count) -> surfaces -> inhaler at two flow
#   rates (200 carriers) -> dispersion (paper Eq. 6) -> FPF tables.
# Run:     dpiflow run workflows/quickstart.yaml
# Results: dpiflow query dispersion -w workflows/quickstart.yaml
#          dpiflow report quickstart -w workflows/quickstart.yaml --out results/quickstart-report
campaign: quickstart
store: ../results/quickstart.sqlite
description: Small end-to-end campaign (fidelity reduced for speed; see docs/quickstart.md for what it costs).
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      drug_fraction_scale: 0.1        # 200 of the 2,000 drug particles: fast, noisier fractions
    sweep:
      velocity: [1 m/s, 5 m/s, 10 m/s, 20 m/s]
      angle: [15 deg, 45 deg, 90 deg]
      orientation: [0]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
  inhaler:
    stage: inhaler
    params:
      carrier: {count: 200}
    sweep:
      carrier.diameter: [100 um]
      inlet_velocity: [30 m/s, 50 m/s]
  dispersion:
    stage: dispersion
    needs: [inhaler, surface]
    match: carrier.diameter
