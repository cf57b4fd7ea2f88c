# A subset of the full experiments 3 and 7 (exp3_vbar_zeta.yaml, exp7_threshold_p0.yaml),
# named as such: the flow threshold of the 48 x 14 internal channel with the
# study's times (develop to 1e5, measure over [1e5, 2e5], sampled every 500; docs/model.md, "Protocol") on a
# zeta grid of 0.01 around it, three seeds a point, at p0 = 3.85 and 4.0 from a
# stationary start. zeta_c is the smallest zeta at which most seeds are ballistic
# (docs/study.md). Each run is 2e5 time units with the validated fast setting (heun
# dt = 0.16, docs/integrators.md); near the threshold a run storms (T1s flipping back and
# forth) and costs most.
#   vmflow sweep expand configs/study/exp3_threshold_full_subset.yaml -o sweeps/thr_full
#   snakemake -s workflow/Snakefile --config sweep=sweeps/thr_full --cores 2
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  integrator: {plugin: heun, dt: 0.16}
  observers:
    - {plugin: log, every: 62500}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: angles, interval: 500, window: measure}
vary:
  - {key: forces.0.p0, values: [3.85, 4.0]}
  - {key: forces.1.zeta, values: [0.03, 0.04, 0.05, 0.06]}
seeds: 3
plots:
  - {out: threshold.png, threshold: true, x: forces.1.zeta, group: [forces.0.p0]}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: [forces.0.p0]}
