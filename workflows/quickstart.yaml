# The whole pipeline on a small grid, in a few minutes on a 2-core laptop (README command 1):
#   impact grid (one carrier size, 4 velocities x 3 angles, reduced drug count) -> surfaces -> inhaler at two flow
#   rates (200 carriers) -> dispersion (paper Eq. 6) -> FPF tables.
# Run:     dpiflow run workflows/quickstart.yaml
# Results: dpiflow query dispersion -w workflows/quickstart.yaml
#          dpiflow report quickstart -w workflows/quickstart.yaml --out results/quickstart-report
campaign: quickstart
store: ../results/quickstart.sqlite
description: Small end-to-end campaign (reduced drug count for speed).
# KNOWN LIMIT (issue 3): above about 2 m/s a drug particle caught between the carrier and the wall is squeezed
# beyond the guard's overlap limit and the impact stops with a clear "guard: overlap ... with wall" diagnostic
# (there is no pinch model yet). The quickstart therefore samples 0.5-3 m/s and lets the surface fit use the
# impacts that finished (min_inputs); inhaler impacts faster than the sampled range are clamped to the domain edge
# and counted in the dispersion view's n_out_of_domain column.
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      drug_fraction_scale: 0.1        # 200 of the 2,000 drug particles: fast, noisier fractions
    sweep:
      velocity: [0.5 m/s, 1 m/s, 2 m/s, 3 m/s]   # see the note above: faster impacts stop on the pinch guard
      angle: [15 deg, 45 deg, 90 deg]
      orientation: [0]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
    min_inputs: 6                     # fit with the impacts that finished (see the note above)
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
