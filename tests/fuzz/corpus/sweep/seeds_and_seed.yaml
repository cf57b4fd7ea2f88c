vmflow_sweep: 1
base: base.yaml
set: {tissue.cells: [12, 6]}
vary:
  - {key: seed, values: [5, 6, 7]}
seeds: 2
