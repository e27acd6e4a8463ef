materials:
  sand: {density: -1500, youngs_modulus: 1e8 Pa}
particles:
  - {position: [0, 0, 60 um], diameter: 100 um, material: sand, velocity: [0, 0, -1 m/s]}
walls:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: sand}
effects: [hertz]
duration: 1 us
