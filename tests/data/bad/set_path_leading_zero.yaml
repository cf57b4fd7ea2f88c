# set: forces.01.K_P=0.5
# expect: --set forces.01.K_P=0.5: error: 'forces.01.K_P': component 2 of the key path, '01', is a list index with a leading zero
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
observers:
  - {plugin: log, every: 10}
