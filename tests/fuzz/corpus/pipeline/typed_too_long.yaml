# expect: error: forces[0].p0: expected a number or a list of 1 to 8 numbers (one per cell type)
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: [1,2,3,4,5,6,7,8,9]}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
observers:
  - {plugin: log, every: 10}
