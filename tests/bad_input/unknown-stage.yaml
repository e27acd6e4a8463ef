campaign: x
tasks:
  fit:
    stage: surfce
