campaign: x
tasks:
  a:
    stage: noop
    executor:
      type: local
      partition: gpu
