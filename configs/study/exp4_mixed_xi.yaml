# experiment 4 (docs/model.md): mixed dissipation (eta = 1) on a 48 x 14 channel: v_bar and beta against the
# substrate friction xi in [1e-5, 1] for several zeta, and the (xi, zeta) phase diagram
# (non-motile / sub-ballistic / ballistic). 11 x 4 x 3 = 132 runs; widths 8 and 20: add
# them to tissue.cells.
#   vmflow sweep expand configs/study/exp4_mixed_xi.yaml -o sweeps/exp4
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp4 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp4_mixed_xi.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_mixed.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
vary:
  - {key: dissipation.xi, logrange: [1e-5, 1, 11]}
  - {key: forces.1.zeta, values: [0.05, 0.1, 0.15, 0.2]}
  - {key: tissue.cells, label: cells, values: [[48, 14]]}
seeds: 3
plots:
  - {out: vbar_vs_xi.png, x: dissipation.xi, y: v_bar, abs: true, group: forces.1.zeta, logx: true}
  - {out: beta_vs_xi.png, x: dissipation.xi, y: msd_beta, group: forces.1.zeta, logx: true}
  - {out: phase.png, phase: true, x: dissipation.xi, group: forces.1.zeta, logx: true}
