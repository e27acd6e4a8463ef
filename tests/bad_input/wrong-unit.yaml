campaign: x
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 m/s}
      drug: {material: mannitol, diameter: 2 um}
      velocity: 4 m/s
      angle: 45 deg
