# The `command` stage: any external program as a cached task (docs/running.md).
# Run from the repository root:  dpiflow run workflows/examples/command-demo.yaml
# The program path is resolved against the directory dpiflow runs in (or on PATH); its content hash is part of
# the stage version, so editing command-demo.sh reruns these tasks and nothing else.
campaign: command-demo
store: ../../results/command-demo.sqlite
tasks:
  square:
    stage: command
    params:
      command: [workflows/examples/command-demo.sh]
      note: any other key is passed through to the program
    sweep:
      x: [1, 2, 3, 4, 5]
    retries: 1
    timeout: 30 s
  total:
    stage: command
    needs: square
    group_by: note
    params:
      command: [workflows/examples/command-demo.sh]
