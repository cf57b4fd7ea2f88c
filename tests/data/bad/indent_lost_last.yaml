# expect: FILE:11:1: error: eta: unknown key 'eta' at the top level; it looks like a key of 'dissipation' above (line 8) that lost its indentation: indent it like the other keys of dissipation
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation:
  plugin: internal
  xi: 1e-5
eta: 1
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
