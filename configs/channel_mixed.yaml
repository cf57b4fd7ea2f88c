# experiment 4 (docs/model.md): mixed dissipation, eta = 1 with substrate friction xi. The study scans xi from
# 1e-5 to ~1: raising xi at fixed eta destroys the ballistic flow. Change xi here or with
# --set dissipation.xi=0.1; eta = 0 is exactly the substrate model.
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [48, 14], perturb: 0.1}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
dissipation: {plugin: mixed, eta: 1, xi: 0.01}
# heun at dt = 0.04: validated against the study's Euler dt = 0.01 at xi = 0.1 and 1
# (docs/integrators.md; heun 0.16 holds only while xi is small, 1e-5). The study's own
# protocol: --set 'integrator={plugin: euler, dt: 0.01}'
integrator: {plugin: heun, dt: 0.04}
t1: {threshold: 0.01, new_length: 0.011}
# The T1 pass keeps every cell simple and the walls keep the tissue inside (docs/physics.md):
# no defect is left at zeta = 0.1, nor at xi = 1e-5, 0.1 and 1 at Euler dt = 0.01 to t = 500
# or heun 0.04 to 480 (docs/reliability.md), so the watchdog keeps its default,
# on_defect: stop. Experiment 4's sweep (configs/study/exp4_mixed_xi.yaml) reaches
# zeta = 0.2, where a cell that no T1 can repair may fold, and sets on_defect: warn itself.
watchdog: {every: 100}
stages:
  - {name: develop, until: 1e5}
  - {name: measure, until: 2e5}
observers:
  - {plugin: log, interval: 100}
  # docs/model.md, "Measurements": sample every 500 over the measuring stage [1e5, 2e5]
  - {plugin: msd, interval: 500, window: measure}
  - {plugin: mean_velocity, interval: 500, window: measure}
  - {plugin: angles, interval: 500, window: measure}
  - {plugin: profiles, interval: 500, window: measure}
  - {plugin: correlations, interval: 5000, window: measure, r_max: 20}
  # pictures: a frame every 1000 (vmflow movie DIR), ParaView snapshots every 1e4
  - {plugin: render, interval: 1000, colour_by: vx}
  - {plugin: vtk, interval: 10000}
