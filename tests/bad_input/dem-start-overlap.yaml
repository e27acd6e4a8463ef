materials:
  glass: {density: 2500, youngs_modulus: 1e8 Pa, poisson: 0.3, damping: 0}
particles:
  - {position: [0, 0, 0], diameter: 10 um, material: glass}
  - {position: [1 um, 0, 0], diameter: 10 um, material: glass}
effects: [hertz]
duration: 1 us
