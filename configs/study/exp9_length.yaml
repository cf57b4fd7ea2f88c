# experiment 9 (docs/model.md): channel length Nx = 200 against 48, Ny = 8 and 14, zeta = 0.1 and 0.2, internal
# dissipation, the study's protocol: row profiles and v_bar. 4 x 2 x 3 = 24 runs (the
# 200-long ones cost ~4x).
#   vmflow sweep expand configs/study/exp9_length.yaml -o sweeps/exp9
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp9 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp9_length.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: profiles, interval: 500, window: measure}
vary:
  - {key: tissue.cells, label: cells, values: [[48, 8], [200, 8], [48, 14], [200, 14]]}
  - {key: forces.1.zeta, values: [0.1, 0.2]}
seeds: 3
plots:
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: tissue.cells}
  - {out: profiles_ny14_200.png, profile: true, x: forces.1.zeta, where: ["tissue.cells=[200, 14]"]}
