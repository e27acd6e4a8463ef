campaign: x
executor: {type: slurm, partiton: gpu}
tasks:
  a:
    stage: noop
