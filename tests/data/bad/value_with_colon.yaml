# expect: FILE:8:20: error: YAML syntax: mapping values are not allowed in this context (a plain value cannot hold ': ': for a mapping inside a mapping write it in braces, {plugin: substrate}, or on the lines below, indented; for text, quote it)
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: plugin: substrate
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
