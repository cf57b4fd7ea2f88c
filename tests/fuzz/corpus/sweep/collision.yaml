vmflow_sweep: 1
base: base.yaml
vary:
  - {key: stages.0.name, values: [a/b, 'a:b', 'a,b', a b]}
