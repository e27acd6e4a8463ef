# The stage I grid of the paper comparison in docs/results/impact-grids.md: one carrier size (100 um, 2,000 drugs), the paper's
# velocities x five angles, one orientation, reduced-modulus profile (E = 1e8 Pa, about 6x cheaper than the
# physical profile). Run:  dpiflow run workflows/impact-grid-reduced.yaml -j 2
# Results: dpiflow query impact -w workflows/impact-grid-reduced.yaml \
#            --columns velocity_m_s,angle_deg,aerosol_fraction,fpf_aerosol,fpf_loaded,rpf_loaded,dpf_loaded
# The physical-modulus grid with 4 orientations (the paper's 96 runs per size) is workflows/impact-grid.yaml.
campaign: impact-grid-reduced
store: ../results/impact-grid.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      # the stage defaults before 2026-12-12 (uniform flow), with which the results in docs/results/impact-grids.md were made
      flow: uniform
      shear_layer: 100 um
      stiffness: reduced
    sweep:
      velocity: [5 m/s, 10 m/s, 15 m/s, 20 m/s]
      angle: [15 deg, 30 deg, 45 deg, 60 deg, 90 deg]
      orientation: [0]
