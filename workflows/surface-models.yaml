# How much do the dispersion tables depend on the response surfaces' form? The paper's Eq. 5 (a quadratic in v
# and theta, the surface stage's default) against a logistic of the same number of coefficients, which stays in
# [0, 1], can be flat at zero below the release threshold and lets the best angle move with velocity. Same
# store and the same impacts and inhaler runs as workflows/paper.yaml (all cached once that campaign has run
# them); only the fits and the joins are new. The 70 um carrier, the first size the paper campaign finishes.
# Run:     dpiflow run workflows/surface-models.yaml -j 2   (not while paper.yaml runs on the same store)
# Results: dpiflow query surface -w workflows/surface-models.yaml --campaign surface-models \
#            --columns key,response,model,r2,cv_rmse
#          dpiflow query dispersion -w workflows/surface-models.yaml --campaign surface-models \
#            --columns key,flow_rate_l_min,fpf_loaded,fpf_loaded_lo,fpf_loaded_hi,fpf_emitted,device_deposition
#          (which model a row used: dpiflow show KEY). Written up in docs/results/paper-campaign.md.
campaign: surface-models
store: ../results/paper.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      stiffness: reduced
    sweep:
      carrier.diameter: [70 um]
      velocity: [1 m/s, 2 m/s, 5 m/s, 10 m/s, 15 m/s, 20 m/s]
      angle: [15 deg, 30 deg, 45 deg, 60 deg, 75 deg, 90 deg]
      orientation: [0, 1, 2, 3]
  surface_eq5:
    stage: surface
    needs: impact
    group_by: carrier.diameter
  surface_logistic:
    stage: surface
    needs: impact
    group_by: carrier.diameter
    params:
      model: "inv_logit(a + b*v + c*theta + d*theta^2 + e*v*theta)"
  inhaler:
    stage: inhaler
    params:
      carrier: {count: 1000}
    sweep:
      carrier.diameter: [70 um]
      inlet_velocity: [30 m/s, 40 m/s, 50 m/s]
  dispersion_eq5:
    stage: dispersion
    needs: [inhaler, surface_eq5]
    match: carrier.diameter
  dispersion_logistic:
    stage: dispersion
    needs: [inhaler, surface_logistic]
    match: carrier.diameter
