# A passive 12 x 12 periodic tissue relaxing on a substrate: the base of the hostile-input
# tests (tests/hostile_*.sh), which change one thing of it at a time.
vmflow: 1
seed: 42
tissue: {lattice: hexagonal, cells: [12, 12], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
t1: {threshold: 0.01, new_length: 0.011}
stages:
  - {name: relax, until: 100}
observers:
  - {plugin: vtk, every: 500}
  - {plugin: log, every: 100}
