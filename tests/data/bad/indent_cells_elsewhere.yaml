# expect: FILE:6:1: error: cells: unknown key 'cells' at the top level; 'cells' is a key of 'tissue' (line 3): indent it under tissue
vmflow: 1
tissue:
  lattice: hexagonal
boundary: {plugin: periodic}
cells: [6, 6]
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
