# experiment 1 (docs/model.md): the same 48 x 14 channel at zeta = 0.1 with substrate friction only (xi = 1):
# it stays chaotic, with no sustained net flow. The study measures substrate runs over
# [3e5, 6e5]; this file keeps the internal run's stages so the two compare step for step
# (add --set stages.1.until=6e5 --set stages.0.until=3e5 for the study's protocol).
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [48, 14], perturb: 0.1}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
dissipation: {plugin: substrate, xi: 1}
# Euler at dt = 0.01, the study's: under substrate friction heun at dt 0.04-0.16 moves beta
# and the flow's direction statistics by more than their error bars (docs/integrators.md)
integrator: {plugin: euler, dt: 0.01}
t1: {threshold: 0.01, new_length: 0.011}
# The T1 pass keeps every cell simple and the walls keep the tissue inside (docs/physics.md):
# under substrate friction no defect is left (seeds 1 and 3, a check every 10 steps;
# docs/reliability.md), so the watchdog keeps its default, on_defect: stop.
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
