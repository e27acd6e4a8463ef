campaign: x
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      angle: 45 deg
    sweep:
      velocity: [5 m/s, 10 m/s, 800 m/s]
