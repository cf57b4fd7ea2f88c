# experiment 5 (docs/model.md): a periodic box of active cells with internal dissipation (eta = 1,
# xi = 1e-5: momentum is conserved, so sum_i v_i = sum_i f_i / xi = 0 to round-off).
# The study uses 200 x 200 cells to t = 2e4 for velocity correlations; this file is a
# 40 x 40 box for a laptop: --set tissue.cells=[200,200] for the study's size.
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [40, 40], perturb: 0.1}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
dissipation: {plugin: internal, eta: 1, xi: 1e-5}
integrator: {plugin: euler, dt: 0.01}
t1: {threshold: 0.01, new_length: 0.011}
stages:
  - {name: run, until: 2e4}
observers:
  - {plugin: log, every: 1000}
  # experiment 5 (docs/model.md): velocity and shape correlations over the second half of the run
  - {plugin: correlations, interval: 500, window: {stage: run, from: 1e4}, r_max: 20}
  - {plugin: render, interval: 1000, colour_by: vx}
