# A paper-like stage I grid (Tong et al. 2015): one carrier size, the paper's velocity x angle grid, 4 orientations
# = 96 impacts sharing one coating run (the `coating` prerequisite is keyed by carrier, drug and coating knobs).
# Run time: NOT YET RUN. With the physical modulus the reference impact took 1.93e6 steps x 2,001 particles,
# 210-243 s CPU (docs/results/impact-reference.md, docs/results/dem-throughput.md): about 6 CPU-hours for the 96 runs.
# workflows/impact-grid-reduced.yaml is the cheaper grid of the comparison in docs/results/impact-grids.md.
campaign: impact-grid-100um
store: ../results/impact-grid-physical.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      stiffness: physical
    sweep:
      velocity: [5 m/s, 10 m/s, 15 m/s, 20 m/s]
      angle: [15 deg, 30 deg, 45 deg, 60 deg, 75 deg, 90 deg]
      orientation: [0, 1, 2, 3]
