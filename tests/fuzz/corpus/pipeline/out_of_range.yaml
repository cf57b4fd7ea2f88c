# expect: FILE:4:54: error: tissue.perturb: 2 is out of range; expected 0 <= perturb <= 1
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 2}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
observers:
  - {plugin: log, every: 10}
