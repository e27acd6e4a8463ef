materials:
  glass: {density: 2500, youngs_modulus: 1e8 Pa, poisson: 0.3, damping: 0}
generate:
  - {count: 0, diameter: 10 um, material: glass, box: [[0, 0, 0], [1 mm, 1 mm, 1 mm]]}
effects: [hertz]
duration: 60 us
