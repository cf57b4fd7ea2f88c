# Quick SPEC 7.9: Nx = 96 against 24 at Ny = 10, zeta = 0.1 and 0.2, internal, develop to
# 3000, measure to 6000, one seed.
#   vmflow sweep expand configs/study/exp9_length_quick.yaml -o sweeps/exp9_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp9_quick --cores 2
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  stages: [{name: develop, until: 3000}, {name: measure, until: 6000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 50, window: measure}
    - {plugin: mean_velocity, interval: 50, window: measure}
    - {plugin: profiles, interval: 50, window: measure}
vary:
  - {key: tissue.cells, label: cells, values: [[24, 10], [96, 10]]}
  - {key: forces.1.zeta, values: [0.1, 0.2]}
plots:
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: tissue.cells}
