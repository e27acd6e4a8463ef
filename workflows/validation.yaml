# The reference paper's experimental check (Tong et al.): polystyrene carriers (d50 82.8 and 277.5 um, TS80 and
# TS230) coated with salbutamol sulphate (4.2 um), 1:50 by mass, impacting at 45 and 90 deg at the impact
# velocities of 60 and 120 L/min.
#
# Drug counts, 1:50 by mass: N_d = (rho_c / rho_d) (D / d)^3 / 50 = 124 (TS80) and 4,659 (TS230)
# [calc, docs/physics-stage1.md section 5].
# Impact velocity [E]: the paper does not give the angle throat's geometry. We take the carrier to hit at the
# mean air velocity of a 19 mm bore (the USP induction port): v = Q / (pi (9.5 mm)^2) = 3.5 m/s at 60 L/min and
# 7.1 m/s at 120 L/min. Change `velocity` below if you know the throat; the key of every other task stays.
# What the paper reports (ordering only; no values are public): more FPF_loaded for the smaller carrier, at
# 90 deg rather than 45 deg, and at the higher flow rate. Results and how they compare (run 2026-12-12, 32 min
# wall at -j 1 on a shared machine): docs/results/validation.md.
#
# Run:     dpiflow run workflows/validation.yaml -j 2
# Results: dpiflow query impact -w workflows/validation.yaml \
#            --columns carrier_diameter_um,velocity_m_s,angle_deg,fpf_loaded,rpf_loaded,dpf_loaded
campaign: validation
store: ../results/validation.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: polystyrene}
      drug: {material: salbutamol, diameter: 4.2 um}
      shear_velocity: 20 m/s
      stiffness: reduced
    sweep:
      - zip:
          carrier.diameter: [82.8 um, 277.5 um]
          drug_count: [124, 4659]
      - grid:
          velocity: [3.5 m/s, 7.1 m/s]     # 60 and 120 L/min [E], see above
          angle: [45 deg, 90 deg]
          orientation: [0, 1, 2, 3]   # the paper's 4 random rotations per condition
