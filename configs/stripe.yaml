# experiment 10 (docs/model.md): a fully periodic tissue with a horizontal stripe of soft, active cells
# (type 1: p0 = 3.85, zeta = 0.1) in solid, passive tissue (type 0: p0 = 1, zeta = 0),
# internal dissipation. The stripe flows along itself and, momentum being conserved, the
# passive bulk is pushed the opposite way. Profiles are averaged over [1e5, 2e5].
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [48, 24], perturb: 0.1}
boundary: {plugin: stripe, width: 6}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: [1, 3.85]}
  - {plugin: active_nematic, zeta: [0, 0.1]}
dissipation: {plugin: internal, eta: 1, xi: 1e-5}
# heun at dt = 0.16, validated on this stripe against the study's Euler dt = 0.01
# (docs/integrators.md); the study's own: --set 'integrator={plugin: euler, dt: 0.01}'
integrator: {plugin: heun, dt: 0.16}
t1: {threshold: 0.01, new_length: 0.011}
stages:
  - {name: develop, until: 1e5}
  - {name: measure, until: 2e5}
observers:
  - {plugin: log, interval: 100}
  # velocity and director profiles across the stripe, averaged over [1e5, 2e5]
  - {plugin: profiles, interval: 500, window: measure}
  - {plugin: render, interval: 1000, colour_by: vx}
  - {plugin: vtk, interval: 10000}
