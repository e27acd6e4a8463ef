# The reference paper's campaign (Tong et al. 2015): carriers 70, 100 and 130 um; the impact grid 5-20 m/s x
# 15-90 deg x 4 orientations (plus 1 and 2 m/s so the release threshold is measured, not extrapolated);
# surfaces per size; inlet velocities 30, 40 and 50 m/s (83 to 138 L/min); the join (Eq. 6).
# Fidelity: full drug counts (686 / 2,000 / 4,394), the reduced-modulus profile (E = 1e8 Pa, the spec's value,
# ~3x cheaper per impact than the physical modulus: docs/results/impact-reference.md). The physical-modulus variant is
# workflows/paper-physical.yaml (the same campaign with `stiffness: physical`; many CPU-hours).
# Run:  dpiflow run workflows/paper.yaml -j 2   (resumable: rerun the command after a stop; `dpiflow plan
#       workflows/paper.yaml` says what is left and estimates its cost). Results and run time: docs/results/paper-campaign.md.
campaign: aerolizer-paper
store: ../results/paper.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      stiffness: reduced
    sweep:
      carrier.diameter: [70 um, 100 um, 130 um]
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
      carrier: {count: 1000}
    sweep:
      carrier.diameter: [70 um, 100 um, 130 um]
      inlet_velocity: [30 m/s, 40 m/s, 50 m/s]
  dispersion:
    stage: dispersion
    needs: [inhaler, surface]
    match: carrier.diameter
