# experiment 2 (docs/model.md): the MSD exponent beta against activity zeta in [0, 0.2] for widths Ny = 8, 14, 20,
# substrate friction against internal dissipation, the study's protocol for each model,
# 3 seeds: 9 x 3 x 2 x 3 = 162 runs.
#   vmflow sweep expand configs/study/exp2_beta_zeta.yaml -o sweeps/exp2
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp2 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp2_beta_zeta.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: angles, interval: 500, window: measure}
vary:
  - {key: forces.1.zeta, range: [0, 0.2, 9]}
  - {key: tissue.cells, label: cells, values: [[48, 8], [48, 14], [48, 20]]}
  - label: model
    cases:
      substrate: {dissipation: {plugin: substrate, xi: 1}, integrator: {plugin: euler, dt: 0.01},
                  stages: [{name: develop, until: 3e5}, {name: measure, until: 6e5}]}
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}}
seeds: 3
plots:
  - {out: beta_vs_zeta.png, x: forces.1.zeta, y: msd_beta, group: [model, tissue.cells]}
  - {out: phase.png, phase: true, x: forces.1.zeta, group: model}
