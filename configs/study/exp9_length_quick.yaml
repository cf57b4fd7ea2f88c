# Quick experiment 9 (docs/model.md): Nx = 96 against 24 at Ny = 10, zeta = 0.1 and 0.2, internal, develop to
# 3000, measure to 6000, one seed.
#   vmflow sweep expand configs/study/exp9_length_quick.yaml -o sweeps/exp9_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp9_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp9_length_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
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
    - {plugin: profiles, interval: 40, window: measure}
vary:
  - {key: tissue.cells, label: cells, values: [[24, 10], [96, 10]]}
  - {key: forces.1.zeta, values: [0.1, 0.2]}
plots:
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: tissue.cells}
