# What a run of the study costs across its flow threshold (docs/study.md, "Cost
# of the full sweeps"): the 48 x 14 internal channel from rest, zeta from 0 to 0.2, one seed,
# 1e4 time units (develop 5e3, measure 5e3), with the study's Euler dt = 0.01 and heun at
# dt = 0.16 and 0.08. Each run's summary.json has its wall_seconds and t1_count, its log.csv
# the T1 rate and the wall clock every 200 time units. bench/run_cost.py tables milliseconds
# and T1s per unit of simulated time against zeta, bench/study_cost.py scales them to the
# full sweeps. About 9 minutes on two cores (measured here).
#   vmflow sweep expand configs/study/cost_threshold.yaml -o sweeps/cost_threshold
#   snakemake -s workflow/Snakefile --config sweep=sweeps/cost_threshold --cores 2
#   /usr/bin/python3 bench/run_cost.py sweeps/cost_threshold
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  stages.0.until: 5000
  stages.1.until: 10000
  observers:
    - {plugin: log, interval: 200}     # T1 rate and wall clock along the run: when it storms
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
vary:
  - key: forces.1.zeta
    values: [0, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15, 0.2]
  - label: method
    cases:
      euler0.01: {integrator: {plugin: euler, dt: 0.01}}
      heun0.16: {integrator: {plugin: heun, dt: 0.16}}
      heun0.08: {integrator: {plugin: heun, dt: 0.08}}
seeds: 1
