# What the study's full-protocol runs cost near the flow threshold, where the T1 storms come
# (docs/study.md, "Cost of the full sweeps"): the 48 x 14 internal channel from rest at
# the activities around its threshold, the study's times (develop to 1e5, measure to 2e5),
# the default heun dt = 0.16, one seed. log.csv has the T1 rate and the wall clock every 1000
# time units: when a run storms and what the storm costs. About 10 minutes on two cores
# (measured here).
#   vmflow sweep expand configs/study/cost_threshold_full.yaml -o sweeps/cost_threshold_full
#   snakemake -s workflow/Snakefile --config sweep=sweeps/cost_threshold_full --cores 2
#   /usr/bin/python3 bench/run_cost.py sweeps/cost_threshold_full
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  observers:
    - {plugin: log, interval: 1000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: angles, interval: 500, window: measure}
vary:
  - key: forces.1.zeta
    values: [0.03, 0.04, 0.05, 0.06]
  - label: method
    cases:
      heun0.16: {}
seeds: 1
