# docs/model.md, "Measurements", flow-start protocol: internal dissipation at activity zeta0 for t0 = 1e5,
# then switch at once to the final activity and dissipation model (here: substrate
# friction at zeta = 0.1, "substrate model started from a flow configuration", experiment 8 (docs/model.md)),
# run t1 = 1e5 and measure t2 = 1e5. Each stage overrides the base file (not the previous
# stage), so every stage reads on its own.
vmflow: 1
seed: 1
tissue: {lattice: hexagonal, cells: [48, 14], perturb: 0.1}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
dissipation: {plugin: internal, eta: 1, xi: 1e-5}
# heun at dt = 0.16 while the dissipation is internal (validated, docs/integrators.md),
# the study's Euler dt = 0.01 once it is substrate friction (where heun is not validated).
# The study's own protocol: --set 'integrator={plugin: euler, dt: 0.01}'
integrator: {plugin: heun, dt: 0.16}
# no defect is left in either model (a check every 10 steps, docs/reliability.md): the
# watchdog keeps its default, on_defect: stop
watchdog: {every: 100}
stages:
  - {name: start_flow, until: 1e5}
  - {name: develop, until: 2e5, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}}
  - {name: measure, until: 3e5, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}}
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
