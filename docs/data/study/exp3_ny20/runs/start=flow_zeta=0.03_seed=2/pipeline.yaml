# resolved pipeline of configs/study/campaign/../../channel_internal.yaml: every default filled in
vmflow: 1
seed: 2
tissue:
  lattice: hexagonal
  cells: [48, 20]
  perturb: 0.1
  cell_area: 1
boundary:
  plugin: channel
  ny_includes_wall_rows: true
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.03}
dissipation:
  plugin: internal
  eta: 1
  xi: 1e-5
  update: auto
  ordering: auto
  reanalyse_growth: 1.2
  reorder_growth: 1.2
  supernodal_flops: 4e5
  profile: false
integrator:
  plugin: heun
  dt: 0.16
t1:
  threshold: 0.01
  new_length: 0.011
  enabled: true
  turnover: 0.5
  skin: 0.05
  log: false
watchdog:
  every: 100
  enabled: true
  area_tolerance: 1e-6
  on_defect: stop
  max_move: 0.1
stages:
  - 
    name: start_flow
    until: 1e5
    set:
      forces.1.zeta: 0.1
  - {name: develop, until: 2e5}
  - {name: measure, until: 3e5}
observers:
  - {plugin: log, every: 62500, timing: true}
  - {plugin: msd, interval: 500, window: measure, fit_fraction: 0.5, motile_threshold: 1, ballistic_beta: 1.9}
  - {plugin: mean_velocity, interval: 500, window: measure}
  - {plugin: angles, interval: 500, window: measure}
  - {plugin: profiles, interval: 500, window: measure, nx: 0, ny: 0}
  - {plugin: render, interval: 1e5, colour_by: vx, scale: run, percentile: 98, width: 1400, directors: true, director_scale: 3}
checkpoint:
  every: 25000
  enabled: true
  minutes: 10
threads: 1
