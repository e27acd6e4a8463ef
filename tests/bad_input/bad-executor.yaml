campaign: x
tasks:
  a:
    stage: noop
    executor: lokal
