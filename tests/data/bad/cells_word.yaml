# expect: error: tissue.cells: 'abc' is not [Nx, Ny]: cells along x and rows across
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: abc, perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
observers:
  - {plugin: log, every: 10}
