# expect: FILE:4:37: error: tissue.cells: a 100000 x 100000 lattice has 20000200000 vertices; a mesh holds at most 268435455
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [100000, 100000], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
observers:
  - {plugin: log, every: 10}
