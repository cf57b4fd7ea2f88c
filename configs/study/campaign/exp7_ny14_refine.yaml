# The refining sweep of exp7_ny14_coarse.yaml, written by tools/refine_threshold.py from the 60 finished
# runs in docs/data/study/exp7_ny14_coarse: each group's threshold bracket sampled at forces.1.zeta = 0.01.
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
seeds: 3
plots:
- out: threshold.png
  threshold: true
  x: forces.1.zeta
  group: [forces.0.p0]
- out: vbar.png
  x: forces.1.zeta
  y: v_bar
  abs: true
  group: [forces.0.p0]
vary:
- label: point
  cases:
    p0_3.7_zeta_0.05: {forces.0.p0: 3.7, forces.1.zeta: 0.05}
    p0_3.8_zeta_0.03: {forces.0.p0: 3.8, forces.1.zeta: 0.03}
    p0_3.9_zeta_0.03: {forces.0.p0: 3.9, forces.1.zeta: 0.03}
    p0_4_zeta_0.03: {forces.0.p0: 4.0, forces.1.zeta: 0.03}
