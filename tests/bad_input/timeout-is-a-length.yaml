campaign: x
tasks:
  a:
    stage: noop
    timeout: 5 m
