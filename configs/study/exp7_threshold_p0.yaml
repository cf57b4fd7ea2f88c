# experiment 7 (docs/model.md): the threshold activity zeta_c against p0 (3.7 to 4) and width, internal
# dissipation. zeta_c is detected as the smallest zeta at which most seeds of a (p0, Ny)
# pair are ballistic (beta > 1.9 and MSD(T/2) >= 1: sustained unidirectional flow; the
# plot's --threshold mode). 5 x 9 x 3 x 2 = 270 runs.
#   vmflow sweep expand configs/study/exp7_threshold_p0.yaml -o sweeps/exp7
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp7 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp7_threshold_p0.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
vary:
  - {key: forces.0.p0, values: [3.7, 3.8, 3.85, 3.9, 4.0]}
  - {key: forces.1.zeta, range: [0, 0.2, 9]}
  - {key: tissue.cells, label: cells, values: [[48, 8], [48, 14], [48, 20]]}
seeds: 2
plots:
  - {out: threshold.png, threshold: true, x: forces.1.zeta, group: [forces.0.p0, tissue.cells]}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: [forces.0.p0],
     where: ["tissue.cells=[48, 14]"]}
