campaign: x
tasks:
  a: {stage: noop
  b: 3
