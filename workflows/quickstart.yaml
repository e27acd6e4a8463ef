# The whole pipeline on a small grid, in a few minutes on a 2-core laptop (README command 1):
#   impact grid (one carrier size, 4 velocities x 3 angles, reduced drug count) -> surfaces -> inhaler at two flow
#   rates (200 carriers) -> dispersion (paper Eq. 6) -> FPF tables.
# Run:     dpiflow run workflows/quickstart.yaml
# Results: dpiflow query dispersion -w workflows/quickstart.yaml   (rows of this campaign; --all-campaigns for all)
#          dpiflow report quickstart -w workflows/quickstart.yaml --out results/quickstart-report
campaign: quickstart
store: ../results/quickstart.sqlite
description: Small end-to-end campaign (reduced drug count for speed).
# Fidelity: reduced drug count (200 of 2,000) and the reduced-modulus profile (E = 1e8 Pa, ~6x fewer steps than
# the default physical profile), so the whole campaign takes a few minutes on 2 cores. Drugs pinched between the
# carrier and the wall are embedded in the wall (the pinch rule, docs/physics-stage1.md). Inhaler impacts outside
# the sampled velocities and angles are clamped to the domain edge and counted in the dispersion view's
# n_out_of_domain column; impacts slower than the threshold release nothing (docs/surfaces.md).
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      drug_fraction_scale: 0.1        # 200 of the 2,000 drug particles: fast, noisier fractions
      stiffness: reduced
    sweep:
      velocity: [1 m/s, 4 m/s, 8 m/s, 16 m/s]
      angle: [15 deg, 45 deg, 90 deg]
      orientation: [0]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
    min_inputs: 9                     # fit even if up to 3 of the 12 impacts fail (each failure is reported)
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
