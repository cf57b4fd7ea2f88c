# Experiment 5's internal 200 x 200 run, continued past the protocol's end to measure C_v(R)
# beyond the campaign table's R = 40 (docs/study.md, "Experiment 5 at full size"): in that
# run C_v stayed above 1/e to R = 40, so its correlation length is longer than the table
# reaches. Started from that run's final state (t = 2e4; state_final.json of
# CAMPAIGN/exp5_full/runs/model=internal_box=b200_seed=1, not committed: 14 MB) with the
# same physics, integrator and T1 rule (below, as its pipeline.resolved.yaml has them), it
# runs 480 more time units and samples C_v, C_Q every 40 to R = 100 (half the box):
#   vmflow run configs/study/exp5_b200_longrange.yaml --state STATE -o OUT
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
  - {plugin: log, every: 625}
  - {plugin: correlations, interval: 40, r_max: 100}
checkpoint: {every: 625}
watchdog: {on_defect: stop, every: 100}
