# 12 impacts gathered by one fan-in group: min_inputs 99 can never be met.
campaign: min-inputs
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
    sweep:
      velocity: [1 m/s, 4 m/s, 8 m/s, 16 m/s]
      angle: [15 deg, 45 deg, 90 deg]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
    min_inputs: 99
