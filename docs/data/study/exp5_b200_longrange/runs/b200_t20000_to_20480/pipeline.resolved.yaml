# resolved pipeline of /work/main/configs/study/exp5_b200_longrange.yaml: every default filled in
vmflow: 1
seed: 1
tissue:
  lattice: hexagonal
  cells: [200, 200]
  perturb: 0.1
  cell_area: 1
boundary:
  plugin: periodic
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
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
stages:
  - {name: beyond, until: 20480}
observers:
  - {plugin: log, every: 625, timing: true}
  - {plugin: correlations, interval: 40, r_max: 100}
checkpoint:
  every: 625
  enabled: true
  minutes: 10
watchdog:
  on_defect: stop
  every: 100
  enabled: true
  area_tolerance: 1e-6
  max_move: 0.1
