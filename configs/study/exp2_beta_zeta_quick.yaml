# Quick experiment 2 (docs/model.md) (about 10 minutes on one core): beta against zeta for 24 x 8 and 24 x 12
# channels, substrate against internal, develop to 3000, measure to 6000, one seed.
#   vmflow sweep expand configs/study/exp2_beta_zeta_quick.yaml -o sweeps/exp2_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp2_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp2_beta_zeta_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  stages: [{name: develop, until: 3000}, {name: measure, until: 6000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
    - {plugin: angles, interval: 40, window: measure}
vary:
  - {key: forces.1.zeta, range: [0, 0.2, 5]}
  - {key: tissue.cells, label: cells, values: [[24, 8], [24, 12]]}
  - label: model
    cases:
      substrate: {dissipation: {plugin: substrate, xi: 1}, integrator: {plugin: euler, dt: 0.01}}
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}}
plots:
  - {out: beta_vs_zeta.png, x: forces.1.zeta, y: msd_beta, group: [model, tissue.cells],
     title: "quick: 24 x Ny, t in [3000, 6000]"}
  - {out: phase.png, phase: true, x: forces.1.zeta, group: model}
