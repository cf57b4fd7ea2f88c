# Quick experiment 7 (docs/model.md): zeta_c against p0 on 24 x 10 channels, internal dissipation, develop to
# 3000, measure to 6000, one seed (detection as in exp7_threshold_p0.yaml).
#   vmflow sweep expand configs/study/exp7_threshold_p0_quick.yaml -o sweeps/exp7_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp7_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp7_threshold_p0_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  tissue.cells: [24, 10]
  stages: [{name: develop, until: 3000}, {name: measure, until: 6000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
vary:
  - {key: forces.0.p0, values: [3.7, 3.85, 4.0]}
  - {key: forces.1.zeta, values: [0.025, 0.05, 0.075, 0.1, 0.15]}
plots:
  - {out: threshold.png, threshold: true, x: forces.1.zeta, group: [forces.0.p0]}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: [forces.0.p0]}
