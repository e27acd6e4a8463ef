# A paper-like stage I grid (Tong et al. 2015): one carrier size, the paper's velocity x angle grid, 4 orientations
# = 96 impacts sharing one coating run (the `coating` prerequisite is keyed by carrier, drug and coating knobs).
# Run time: NOT YET RUN (see docs/impact.md for what has been measured). With the physical modulus each impact
# takes ~4e5 steps x 2001 particles; expect hours on 2 cores. stiffness: reduced is ~6x cheaper but see
# docs/impact.md: at 15-20 m/s the reduced modulus lets the carrier sink deeper into the wall than a drug is
# thick, and such impacts stop with the guard's "pinched" diagnostic.
campaign: impact-grid-100um
store: results/impact-grid.sqlite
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
