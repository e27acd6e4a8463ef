# The reference paper's campaign (Tong et al. 2015): carriers 70, 100 and 130 um; the impact grid 5-20 m/s x
# 15-90 deg x 4 orientations (plus 1 and 2 m/s so the release threshold is measured, not extrapolated);
# surfaces per size; inlet velocities 30, 40 and 50 m/s (83 to 138 L/min); the join (Eq. 6).
# Physical-modulus variant of workflows/paper.yaml (materials' own moduli, E = 3.45 GPa lactose / mannitol,
# 2.5 GPa wall; full drug counts). One reference impact costs ~210 s CPU (docs/results/impact-reference.md), so the 432 impacts
# are tens of CPU-hours on this machine (2 cores): plan it with `dpiflow plan` before you start.
# Run:  dpiflow run workflows/paper-physical.yaml -j 2   (resumable: rerun the command after a stop; `dpiflow plan
#       workflows/paper-physical.yaml` says what is left and estimates its cost). Not run yet.
campaign: aerolizer-paper-physical
store: ../results/paper-physical.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      stiffness: physical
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
