vmflow_sweep: 1
base: base.yaml
vary:
  - {key: seed, values: [5, 6, 7]}
  - {key: forces.1.zeta, range: [0.1000001, 0.1000002, 3]}
