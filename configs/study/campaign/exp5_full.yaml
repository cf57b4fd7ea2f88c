# Campaign item 4 (docs/study.md, "The campaign"): experiment 5 at full size. Velocity and
# shape correlations C_v(R), C_Q(R) and their correlation lengths in a periodic tissue at
# zeta = 0.1 to t = 2e4, measured over [1e4, 2e4] (sampled every 500), with internal
# dissipation (eta = 1, xi = 1e-5) and with substrate friction (xi = 1), in the study's
# 200 x 200 box and in a 100 x 100 one (how the length depends on the box). Internal runs
# at heun dt = 0.16, validated for the periodic tissue by exp5_validate_periodic_2 (C_v's
# length within its 3-seed error of Euler 0.01's); substrate runs at the study's Euler
# dt = 0.01, its validated setting. One seed each: 4 runs, about 8 core-hours, the 200 x 200
# internal one about 5 of them. A checkpoint every 2500 steps (minutes of wall time). A
# defect is counted, not fatal (watchdog_defects in summary.json).
#   vmflow sweep expand configs/study/campaign/exp5_full.yaml -o CAMPAIGN/exp5_full
vmflow_sweep: 1
base: ../../periodic_internal.yaml
set:
  stages: [{name: run, until: 2e4}]
  checkpoint: {every: 2500}
  watchdog: {on_defect: warn}
  observers:
    - {plugin: log, every: 25000}
    - {plugin: correlations, interval: 500, window: {stage: run, from: 1e4}, r_max: 40}
    - {plugin: render, interval: 1e4, colour_by: vx}
vary:
  - label: model
    cases:
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}, integrator: {plugin: heun, dt: 0.16}}
      substrate: {dissipation: {plugin: substrate, xi: 1}, integrator: {plugin: euler, dt: 0.01}}
  - label: box
    cases:
      b200: {tissue.cells: [200, 200]}
      b100: {tissue.cells: [100, 100]}
seeds: 1
plots:
  - {out: correlations.png, corr: true, group: [model, box], title: "periodic tissue, zeta = 0.1"}
