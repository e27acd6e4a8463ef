# What the time step costs and buys on the paper's reference impact (issue 3, "show what accuracy costs in
# time"): 100 um carrier, 2,000 drugs, 15 m/s, 45 deg, reduced-modulus profile (E = 1e8 Pa), the stage defaults
# otherwise, six orientations at each of five steps. `dt: 0 s` is the step derived at launch (`dt_rule:
# launch`: 0.1 x the Rayleigh time, limited to 30 steps per Hertz contact of a drug on the wall at the impact
# speed, 1.28 ns here; the adaptive rule, now the default, is studied in workflows/impact-adaptive.yaml);
# the others are fixed (above 1.28 ns the stage warns that they give fewer than 30 steps per contact). 2.1 ns is
# the spec's plain rule, 0.1 x the Rayleigh time of the drug. The rule is in docs/impact.md, "Time step"; the results in docs/results/impact-time-step.md.
# Run:     dpiflow run workflows/impact-timestep.yaml -j 2
# Results: dpiflow tradeoff impact -w workflows/impact-timestep.yaml --group velocity_m_s,angle_deg --by dt_s \
#            --responses fpf_loaded,rpf_loaded,dpf_loaded,fpf_aerosol --cost cpu_s,steps,end_time_s
campaign: impact-timestep
store: ../results/impact-timestep.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 15 m/s
      angle: 45 deg
      stiffness: reduced
      dt_rule: launch
    sweep:
      dt: [0 s, 0.8 ns, 1.6 ns, 2.1 ns, 2.6 ns]
      orientation: [0, 1, 2, 3, 4, 5]
  # a harder point (the fastest head-on impact of the grid): does the plain rule still hold? Three orientations
  impact_head_on:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 20 m/s
      angle: 90 deg
      stiffness: reduced
      dt_rule: launch
    sweep:
      dt: [0 s, 2.1 ns]
      orientation: [0, 1, 2]
