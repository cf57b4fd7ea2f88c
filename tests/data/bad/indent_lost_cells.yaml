# expect: FILE:6:3: error: YAML syntax: did not find expected key while parsing a block mapping (line 5, 'cells', is indented less than the lines around it: it ends the mapping they are in, and line 6, indented deeper, cannot follow it; line 5 probably lost its indentation: indent it by 2 like its neighbours)
vmflow: 1
tissue:
  lattice: hexagonal
cells: [6, 6]
  perturb: 0.1
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
