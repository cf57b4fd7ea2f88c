# expect: FILE:11:31: error: YAML input: invalid leading UTF-8 octet (0xff)
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1} # ÿ
observers:
  - {plugin: log, every: 10}
