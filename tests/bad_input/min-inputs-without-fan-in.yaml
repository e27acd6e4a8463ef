campaign: x
tasks:
  d:
    stage: noop
    min_inputs: 2
