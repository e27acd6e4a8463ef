# What the adaptive step's cap costs and buys: `dt_factor` (the cap, as a fraction of the drug's Rayleigh
# time; default 0.1, "common DEM practice is 0.1-0.3", docs/physics-stage1.md section 4) at 0.1, 0.15, 0.2 and
# 0.3 with `dt_rule: adaptive`, on the paper's reference impact (100 um carrier, 2,000 drugs, 15 m/s, 45 deg,
# reduced modulus, six orientations), on the grid's fastest head-on impact (20 m/s, 90 deg, three
# orientations) and on the reference impact with the physical modulus (0.1 and 0.2, four orientations). The
# coating prerequisite takes the same dt_factor (its key includes it), so each factor has its own coated
# carrier. The 0.1 points are those of workflows/impact-adaptive.yaml (same store, same keys: not rerun).
# The fourth task checks what sets the largest step above 0.15 in the reduced profile: 60 us of orientation 0
# at dt_factor 0.2 with the vdW cut-off, and so the interaction range of the lookahead bound
# (range / (2 max |v|)), at 100 and at 200 nm.
# The results are in docs/results/impact-dt-factor.md.
# Run:     dpiflow run workflows/impact-dt-factor.yaml -j 2
# Results: dpiflow tradeoff impact -w workflows/impact-dt-factor.yaml --group velocity_m_s,angle_deg,stiffness \
#            --by dt_factor --reference 0.1 \
#            --responses fpf_loaded,rpf_loaded,dpf_loaded,fpf_aerosol --cost cpu_s,steps,dt_s,end_time_s
campaign: impact-dt-factor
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
      dt_rule: adaptive
    sweep:
      dt_factor: [0.1, 0.15, 0.2, 0.3]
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
      dt_rule: adaptive
    sweep:
      dt_factor: [0.1, 0.15, 0.2, 0.3]
      orientation: [0, 1, 2]
  impact_physical:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 15 m/s
      angle: 45 deg
      stiffness: physical
      dt_rule: adaptive
    sweep:
      dt_factor: [0.1, 0.2]
      orientation: [0, 1, 2, 3]
  # 60 us windows: is the largest step the lookahead bound's (it would double with the range) or another term's?
  impact_range:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      velocity: 15 m/s
      angle: 45 deg
      stiffness: reduced
      dt_rule: adaptive
      dt_factor: 0.2
      orientation: 0
      max_time: 60 us
      end_window: 60 us
    sweep:
      h_cut: [100 nm, 200 nm]
