vmflow_sweep: 1
base: base.yaml
vary:
  - {key: a, range: [0, 1, 10000]}
  - {key: b, logrange: [1e-5, 1, 10000]}
  - {key: c, range: [0, 1, 10000]}
  - {key: d, range: [0, 1, 10000]}
  - {key: e, range: [0, 1, 10000]}
  - {key: f, range: [0, 1, 10000]}
seeds: 100000000
