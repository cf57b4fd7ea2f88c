# Campaign item 5 (docs/study.md, "The campaign"): experiment 3's flow threshold of the
# 48 x 8 internal channel at p0 = 3.85 with the full protocol, as exp3_ny14.yaml at Ny = 14:
# from the stationary start, develop to 1e5 and measure over [1e5, 2e5]; from the flow start,
# zeta0 = 0.1 to 1e5, the run's zeta to 2e5, measure over [2e5, 3e5]; sampled every 500.
# zeta from 0.01 to 0.08: a narrower channel may need more activity to flow (the quick variant's flow grew with width); 3 seeds: 48 runs. heun dt = 0.16 (docs/integrators.md: validated
# at Ny = 8 and 20); a checkpoint every 25000 steps (4000 time units).
#   vmflow sweep expand configs/study/campaign/exp3_ny8.yaml -o CAMPAIGN/exp3_ny8
vmflow_sweep: 1
base: ../../channel_internal.yaml
set:
  tissue.cells: [48, 8]
  checkpoint: {every: 25000}
  observers:
    - {plugin: log, every: 62500}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: angles, interval: 500, window: measure}
    - {plugin: profiles, interval: 500, window: measure}
    - {plugin: render, interval: 1e5, colour_by: vx}
vary:
  - label: start
    cases:
      stationary: {}
      flow: {stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.1}},
                      {name: develop, until: 2e5}, {name: measure, until: 3e5}]}
  - {key: forces.1.zeta, values: [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08]}
seeds: 3
plots:
  - {out: threshold.png, threshold: true, x: forces.1.zeta, group: [start]}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: [start]}
  - {out: profiles.png, profile: true, x: forces.1.zeta, where: [start=stationary]}
