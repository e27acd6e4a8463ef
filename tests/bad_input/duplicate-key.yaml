campaign: x
tasks:
  a: {stage: noop}
  a: {stage: noop}
