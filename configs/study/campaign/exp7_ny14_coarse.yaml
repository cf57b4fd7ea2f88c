# Campaign item 2, first pass (docs/study.md, "The campaign"): experiment 7's flow threshold
# zeta_c against the target shape index p0 at Ny = 14, from the stationary start with the full
# protocol (develop to 1e5, measure over [1e5, 2e5], sampled every 500). A coarse zeta grid of
# 0.02; exp7_ny14_refine.yaml then places each threshold within 0.01. p0 = 3.85 is measured
# on a 0.01 grid by exp3_ny14.yaml. 4 x 5 x 3 = 60 runs, heun dt = 0.16 (docs/integrators.md),
# a checkpoint every 25000 steps.
#   vmflow sweep expand configs/study/campaign/exp7_ny14_coarse.yaml -o CAMPAIGN/exp7_ny14_coarse
vmflow_sweep: 1
base: ../../channel_internal.yaml
set:
  checkpoint: {every: 25000}
  observers:
    - {plugin: log, every: 62500}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: angles, interval: 500, window: measure}
    - {plugin: profiles, interval: 500, window: measure}
    - {plugin: render, interval: 1e5, colour_by: vx}
vary:
  - {key: forces.0.p0, values: [3.7, 3.8, 3.9, 4.0]}
  - {key: forces.1.zeta, values: [0.02, 0.04, 0.06, 0.08, 0.1]}
seeds: 3
plots:
  - {out: threshold.png, threshold: true, x: forces.1.zeta, group: [forces.0.p0]}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: [forces.0.p0]}
