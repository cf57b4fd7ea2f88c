# Experiment 5's internal 200 x 200 run, continued past the protocol's end to measure C_v(R)
# beyond the campaign table's R = 40 (docs/study.md, "Experiment 5 at full size"): in that
# run C_v stayed above 1/e to R = 40, so its correlation length is longer than the table
# reaches. Started from that run's final state (t = 2e4: state_final.json of
# CAMPAIGN/exp5_full/runs/model=internal_box=b200_seed=1, not committed, 14 MB) with the
# same physics, integrator and T1 rule as campaign/exp5_full.yaml's internal case, it runs
# 480 more time units and samples C_v, C_Q every 40 to R = 100. A sweep of one run, so
# that its pipeline is made from the same base as the campaign's:
#   vmflow sweep expand configs/study/exp5_b200_longrange.yaml -o DIR
#   vmflow run DIR/runs/box=b200/pipeline.yaml --state STATE -o OUT
vmflow_sweep: 1
base: ../periodic_internal.yaml
set:
  integrator: {plugin: heun, dt: 0.16}
  stages: [{name: beyond, until: 20480}]
  checkpoint: {every: 625}
  observers:
    - {plugin: log, every: 625}
    - {plugin: correlations, interval: 40, r_max: 100}
vary:
  - label: box
    cases:
      b200: {tissue.cells: [200, 200]}
