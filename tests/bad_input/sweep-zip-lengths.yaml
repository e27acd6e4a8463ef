campaign: x
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
    sweep:
      zip: {velocity: [1 m/s, 2 m/s, 3 m/s], angle: [10 deg, 20 deg]}
