# What the adaptive time step (`dt_rule: adaptive`) costs and buys against the step derived once at launch
# (`dt_rule: launch`) on the paper's reference impact (100 um carrier, 2,000 drugs, 15 m/s, 45 deg, reduced
# modulus, six orientations), on the fastest head-on impact of the grid (20 m/s, 90 deg, three orientations)
# and on the reference impact with the physical modulus (four orientations; ~1 h of CPU of the workflow's
# ~2.5 h). The launch rule takes 30 steps per Hertz contact of a drug on the wall at the impact speed for the
# whole run; the adaptive one re-applies that criterion after every step at the largest speed of
# approach among the pairs in range (a pair in contact: the speed its stored Hertz energy says it hit with),
# capped at dt_factor x the Rayleigh time. The rule is in docs/impact.md, "Time step"; the results in docs/results/impact-adaptive-step.md.
# Run:     dpiflow run workflows/impact-adaptive.yaml -j 2
# Results: dpiflow tradeoff impact -w workflows/impact-adaptive.yaml --group velocity_m_s,angle_deg,stiffness \
#            --where 'link_hysteresis_nm < 2' --by dt_rule --reference launch \
#            --responses fpf_loaded,rpf_loaded,dpf_loaded,fpf_aerosol --cost cpu_s,steps,dt_s,end_time_s
# The third task asks whether the run's length (0.1 ms after the last class change) is set by drugs
# flickering at the link distance: the classification does not act on the motion, so the same six runs are
# classified with links that break only beyond h_link + 10 nm or + 50 nm:
#          dpiflow tradeoff impact -w workflows/impact-adaptive.yaml --where 'dt_rule = adaptive' \
#            --where 'velocity_m_s = 15' --where 'stiffness = reduced' --by link_hysteresis_nm --reference 1 \
#            --responses fpf_loaded,rpf_loaded,dpf_loaded --cost cpu_s,end_time_s
campaign: impact-adaptive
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
    sweep:
      dt_rule: [launch, adaptive]
      orientation: [0, 1, 2, 3, 4, 5]
  impact_head_on:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 20 m/s
      angle: 90 deg
      stiffness: reduced
    sweep:
      dt_rule: [launch, adaptive]
      orientation: [0, 1, 2]
  impact_link:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 15 m/s
      angle: 45 deg
      stiffness: reduced
      dt_rule: adaptive
    sweep:
      link_hysteresis: [10 nm, 50 nm]
      orientation: [0, 1, 2, 3, 4, 5]
  # the physical modulus (3.45 GPa drug and carrier, 2.5 GPa wall): launch step 0.31 ns, cap 0.36 ns
  impact_physical:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 15 m/s
      angle: 45 deg
      stiffness: physical
    sweep:
      dt_rule: [launch, adaptive]
      orientation: [0, 1, 2, 3]
