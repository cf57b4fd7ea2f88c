# The quickstart tissue with an extra, out-of-tree energy term.
vmflow: 1
seed: 3
tissue: {lattice: hexagonal, cells: [8, 8], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}
  - {plugin: line_tension, Lambda: 0.05}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages: [{name: relax, until: 10}]
observers: [{plugin: log, every: 100}]
