vmflow_sweep: 1
base: base.yaml
set: {forces.1.zeta: 0.1, dissipation.xi: 2}
vary:
  - {key: forces.1.zeta, values: [0.2]}
  - {key: dissipation, values: [{plugin: substrate, xi: 1}]}
  - label: m
    cases:
      a: {t1.threshold: 1, t1: {enabled: false}}
      b: {t1: {enabled: false}, t1.threshold: 1}
