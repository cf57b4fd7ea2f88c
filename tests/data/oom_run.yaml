# A short run through every part that allocates as it goes: internal dissipation (CHOLMOD),
# T1s (and t1.csv), two stages (the second restarts a force), checkpoints, every observer
# but render and h5 (cairo and HDF5 are not ours to audit): tests/oom_sweep.sh fails its
# allocations one at a time.
vmflow: 1
seed: 7
tissue: {lattice: hexagonal, cells: [8, 8], perturb: 0.3}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.2}
dissipation: {plugin: internal, eta: 1, xi: 1e-5}
integrator: {plugin: euler, dt: 0.01}
t1: {threshold: 0.2, new_length: 0.22, log: true}
checkpoint: {every: 20}
stages:
  - {name: a, until: 3}
  - {name: b, until: 6, set: {forces.1.zeta: 0.3}}
observers:
  - {plugin: log, every: 10}
  - {plugin: msd, interval: 0.2, window: b}
  - {plugin: mean_velocity, interval: 0.2, window: b}
  - {plugin: angles, interval: 0.2}
  - {plugin: correlations, interval: 0.5}
  - {plugin: profiles, interval: 0.5}
  - {plugin: state, interval: 1}
  - {plugin: vtk, interval: 1}
