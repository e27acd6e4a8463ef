# Two groups (70 um: 3 impacts, 100 um: 1 impact): min_inputs 2 holds for one group only; refused per group.
campaign: min-inputs-groups
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 70 um}
      drug: {material: mannitol, diameter: 2 um}
      angle: 45 deg
    sweep:
      velocity: [1 m/s, 4 m/s, 8 m/s]
  impact_big:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      angle: 45 deg
      velocity: 4 m/s
  surface:
    stage: surface
    needs: [impact, impact_big]
    group_by: carrier.diameter
    min_inputs: 2
