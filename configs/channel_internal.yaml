# experiment 1 (docs/model.md): a 48 x 14 channel of active nematic cells (zeta = 0.1) with internal
# (vertex-vertex) dissipation. Flows emerge by t1 = 1e5 and are measured to t = 2e5.
# The 14 rows include the two rows of wall cells (boundary.ny_includes_wall_rows).
# Swap the dissipation model in one line: see channel_substrate.yaml, channel_mixed.yaml.
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [48, 14], perturb: 0.1}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
dissipation: {plugin: internal, eta: 1, xi: 1e-5}
# heun at dt = 0.16: validated against the study's Euler dt = 0.01 in every internal corner
# of the study, 4-8x less wall time (docs/integrators.md, "The fast setting across the
# study"). The study's own protocol: --set 'integrator={plugin: euler, dt: 0.01}'
integrator: {plugin: heun, dt: 0.16}
t1: {threshold: 0.01, new_length: 0.011}
# The T1 pass keeps every cell simple and the walls keep the tissue inside (docs/physics.md):
# no defect is left at zeta = 0.1, nor in any corner of the study at Euler dt = 0.01 to
# t = 500 or the fast setting to 480 (docs/reliability.md), so the watchdog keeps its
# default, on_defect: stop. The study's sweeps that reach zeta = 0.2 at the fast setting
# (configs/study/), where now and then the model's forces fold a wall cell or the heun step
# a knot of short junctions at a sharp corner, which no T1 can repair, set on_defect: warn
# themselves (docs/reliability.md names both).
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
