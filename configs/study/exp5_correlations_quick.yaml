# Quick experiment 5 (docs/model.md): C_v(R), C_Q(R) in a 40 x 40 periodic tissue to t = 2000 (measured over
# [1000, 2000]), internal, mixed xi = 0.1 and substrate. One seed.
#   vmflow sweep expand configs/study/exp5_correlations_quick.yaml -o sweeps/exp5_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp5_quick --cores 2
# Integrator: the study's Euler dt = 0.01 (the periodic tissue's fast setting is not
# validated yet: docs/integrators.md).
vmflow_sweep: 1
base: ../periodic_internal.yaml
set:
  stages: [{name: run, until: 2000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: correlations, interval: 40, window: {stage: run, from: 1000}, r_max: 20}
vary:
  - label: model
    cases:
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}}
      xi1e-1: {dissipation: {plugin: mixed, eta: 1, xi: 0.1}}
      substrate: {dissipation: {plugin: substrate, xi: 1}}
plots:
  - {out: correlations.png, corr: true, group: model, title: "quick: 40 x 40, zeta = 0.1"}
