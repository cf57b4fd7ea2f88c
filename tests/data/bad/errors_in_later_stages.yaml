# expect: error: forces[0].plugin: unknown plugin 'area_perimetr' (did you mean 'area_perimeter'?)
# expect: error: observers[0].every: 0 is out of range
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimetr, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
  - {name: more, until: 2, set: {observers.0.every: 0}}
observers:
  - {plugin: log, every: 10}
