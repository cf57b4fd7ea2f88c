# experiment 5 (docs/model.md): velocity and shape correlations C_v(R), C_Q(R) in a 200 x 200 periodic tissue
# at zeta = 0.1 to t = 2e4 (measured over [1e4, 2e4]), internal/mixed dissipation with
# eta = 1 at several xi, and the substrate model. 4 cases x 2 seeds = 8 runs.
#   vmflow sweep expand configs/study/exp5_correlations.yaml -o sweeps/exp5
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp5 --cores 2
# Integrator: the study's Euler dt = 0.01. heun dt = 0.16 is validated for the internal
# case (docs/integrators.md, "The defaults"; the campaign's exp5_full.yaml uses it), not for
# the mixed ones.
vmflow_sweep: 1
base: ../periodic_internal.yaml
set:
  tissue.cells: [200, 200]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: correlations, interval: 500, window: {stage: run, from: 1e4}, r_max: 40}
vary:
  - label: model
    cases:
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}}
      xi1e-3: {dissipation: {plugin: mixed, eta: 1, xi: 1e-3}}
      xi1e-1: {dissipation: {plugin: mixed, eta: 1, xi: 0.1}}
      substrate: {dissipation: {plugin: substrate, xi: 1}}
seeds: 2
plots:
  - {out: correlations.png, corr: true, group: model, title: "200 x 200, zeta = 0.1"}
