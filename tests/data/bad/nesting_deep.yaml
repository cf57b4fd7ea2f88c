# expect: FILE:7:96: error: YAML nesting deeper than 64 levels
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
observers:
  - {plugin: log, every: 10}
