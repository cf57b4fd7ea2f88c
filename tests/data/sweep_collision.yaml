# Two values that map to one run folder (a/b and a:b both give axb): an error naming both
# runs (the sample in docs/sweeps.md).
vmflow_sweep: 1
base: ../../configs/quickstart.yaml
vary:
  - {key: stages.0.name, values: [a/b, a:b]}
