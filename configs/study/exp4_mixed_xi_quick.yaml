# Quick SPEC 7.4 (about 10 minutes on one core): mixed dissipation (eta = 1) on a 24 x 10
# channel, xi in [1e-5, 1] (6 values) for zeta = 0.05, 0.1, 0.2; develop to 3000, measure to
# 6000, one seed.
#   vmflow sweep expand configs/study/exp4_mixed_xi_quick.yaml -o sweeps/exp4_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp4_quick --cores 2
vmflow_sweep: 1
base: ../channel_mixed.yaml
set:
  tissue.cells: [24, 10]
  stages: [{name: develop, until: 3000}, {name: measure, until: 6000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 50, window: measure}
    - {plugin: mean_velocity, interval: 50, window: measure}
vary:
  - {key: dissipation.xi, logrange: [1e-5, 1, 6]}
  - {key: forces.1.zeta, values: [0.05, 0.1, 0.2]}
plots:
  - {out: vbar_vs_xi.png, x: dissipation.xi, y: v_bar, abs: true, group: forces.1.zeta, logx: true,
     title: "quick: mixed, 24 x 10"}
  - {out: beta_vs_xi.png, x: dissipation.xi, y: msd_beta, group: forces.1.zeta, logx: true}
  - {out: phase.png, phase: true, x: dissipation.xi, group: forces.1.zeta, logx: true}
