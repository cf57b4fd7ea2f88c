# Quick experiment 4 (docs/model.md) (about 10 minutes on one core): mixed dissipation (eta = 1) on a 24 x 10
# channel, xi in [1e-5, 1] (6 values) for zeta = 0.05, 0.1, 0.2; develop to 3000, measure to
# 6000, one seed.
#   vmflow sweep expand configs/study/exp4_mixed_xi_quick.yaml -o sweeps/exp4_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp4_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp4_mixed_xi_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_mixed.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  tissue.cells: [24, 10]
  stages: [{name: develop, until: 3000}, {name: measure, until: 6000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
vary:
  - {key: dissipation.xi, logrange: [1e-5, 1, 6]}
  - {key: forces.1.zeta, values: [0.05, 0.1, 0.2]}
plots:
  - {out: vbar_vs_xi.png, x: dissipation.xi, y: v_bar, abs: true, group: forces.1.zeta, logx: true,
     title: "quick: mixed, 24 x 10"}
  - {out: beta_vs_xi.png, x: dissipation.xi, y: msd_beta, group: forces.1.zeta, logx: true}
  - {out: phase.png, phase: true, x: dissipation.xi, group: forces.1.zeta, logx: true}
