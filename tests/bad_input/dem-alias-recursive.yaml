materials: &m
  glass: {density: 2500, youngs_modulus: 1e8 Pa, poisson: 0.3, damping: 0, more: *m}
particles:
  - {position: [0, 0, 60 um], diameter: 100 um, material: glass}
duration: 60 us
