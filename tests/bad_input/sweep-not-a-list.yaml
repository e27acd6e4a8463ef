campaign: x
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      angle: 45 deg
    sweep: {velocity: 3 m/s}
