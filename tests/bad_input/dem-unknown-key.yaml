materials:
  glass: {density: 2500, youngs_modulus: 1e8 Pa, poisson: 0.3, damping: 0}
particles:
  - {position: [0, 0, 60 um], diamter: 100 um, material: glass}
effects: [hertz]
duration: 60 us
