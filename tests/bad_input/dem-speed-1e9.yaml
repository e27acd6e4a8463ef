materials:
  glass: {density: 2500, youngs_modulus: 1e8 Pa, poisson: 0.3, damping: 0}
particles:
  - {position: [0, 0, 60 um], diameter: 100 um, material: glass, velocity: [0, 0, -1e9 m/s]}
walls:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
effects: [hertz]
duration: 60 us
