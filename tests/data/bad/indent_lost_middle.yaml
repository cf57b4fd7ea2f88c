# expect: FILE:11:5: error: YAML syntax: mapping values are not allowed in this context (line 10, 'eta', is indented less than the lines around it: it ends the mapping they are in, and line 11, indented deeper, cannot follow it; line 10 probably lost its indentation: indent it by 2 like its neighbours)
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation:
  plugin: internal
eta: 1
  xi: 1e-5
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
