campaign: x
tasks:
  a:
    stage: noop
    executor: {type: slurm, mem: 4 parsecs, pack: 0, sbatch_options: --exclusive}
