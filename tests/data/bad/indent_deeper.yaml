# expect: FILE:11:8: error: YAML syntax: mapping values are not allowed in this context (line 11 is indented deeper than 'plugin' on line 10, so it reads as more of that key's value; to make it another key of the same mapping, indent it like 'plugin', by 2)
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
# eta is indented under the value of plugin
dissipation:
  plugin: internal
    eta: 1
  xi: 1e-5
integrator: {plugin: euler, dt: 0.01}
stages:
  - {name: relax, until: 1}
