campaign: x
tasks:
  c: {stage: dispersion, needs: d}
  d: {stage: dispersion, needs: [c]}
