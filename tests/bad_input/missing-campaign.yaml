tasks:
  a: {stage: noop}
