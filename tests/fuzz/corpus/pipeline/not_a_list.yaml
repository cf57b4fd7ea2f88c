# expect: error: forces: expected a list of energy plugins, got a mapping
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  {plugin: area_perimeter}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
observers:
  - {plugin: log, every: 10}
