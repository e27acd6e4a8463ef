# Which stage I parameters move the reference case most (docs/results/impact-sensitivity.md): the paper's reference
# impact (100 um carrier, 2,000 drugs, 15 m/s, 45 deg, reduced-modulus profile) with one parameter changed at a
# time, plus three more orientations of the unchanged case so that a change can be set against the orientation
# scatter. It shares the store of workflows/impact-grid-reduced.yaml, whose 15 m/s, 45 deg point (orientation 0)
# is the base case here: a store that holds that grid reuses it (and its coating) instead of recomputing it.
# Run:     dpiflow run workflows/impact-sensitivity.yaml -j 2
# Results: dpiflow query impact -w workflows/impact-sensitivity.yaml --campaign impact-sensitivity \
#            --columns orientation,aerosol_fraction,fpf_aerosol,fpf_loaded,rpf_loaded,dpf_loaded,wall_s
#          (the changed parameter of each row is in its key: dpiflow show KEY)
campaign: impact-sensitivity
store: ../results/impact-grid.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      shear_velocity: 20 m/s
      # the stage defaults before 2026-12-12 (uniform flow), with which the results in docs/results/impact-sensitivity.md were made
      flow: uniform
      shear_layer: 100 um
      stiffness: reduced
      velocity: 15 m/s
      angle: 45 deg
    sweep:
      list:
        - {orientation: 0}
        - {orientation: 1}
        - {orientation: 2}
        - {orientation: 3}
        # minimum separation: adhesion scales as 1/h_min^2 (default 0.4 nm)
        - {h_min: 0.2 nm}
        - {h_min: 1 nm}
        - {h_min: 0.3 nm}     # between the two: where the paper's ~18% FPF_loaded would lie
        # normal and tangential damping c_n of every body (default 0.3)
        - {carrier.damping: 0.1, drug.damping: 0.1, wall.damping: 0.1}
        - {carrier.damping: 0.6, drug.damping: 0.6, wall.damping: 0.6}
        - {carrier.damping: 0.4, drug.damping: 0.4, wall.damping: 0.4}
        # sliding friction mu_s of every body (default 0.3)
        - {carrier.friction: 0.1, drug.friction: 0.1, wall.friction: 0.1}
        - {carrier.friction: 0.6, drug.friction: 0.6, wall.friction: 0.6}
        # modulus of the reduced profile (default 1e8 Pa; the physical profile is measured apart, docs/results/impact-reference.md)
        - {reduced_modulus: 3e8 Pa}
        # the pinch rule's threshold (default 0.2 drug radii)
        - {pinch_overlap: 0.1}
        - {pinch_overlap: 0.4}
