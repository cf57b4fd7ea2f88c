# experiment 3 (docs/model.md): mean velocity v_bar against zeta for widths Ny = 8, 14, 20 with internal
# dissipation, from the stationary start and from the flow start (docs/model.md, "Protocol": internal at
# zeta0 = 0.1 for t0 = 1e5, then the run's zeta for 1e5 and measure 1e5); row profiles of v_x
# against zeta for Ny = 14. 9 x 3 x 2 x 3 = 162 runs.
#   vmflow sweep expand configs/study/exp3_vbar_zeta.yaml -o sweeps/exp3
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp3 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp3_vbar_zeta.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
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
  - {key: forces.1.zeta, range: [0, 0.2, 9]}
  - {key: tissue.cells, label: cells, values: [[48, 8], [48, 14], [48, 20]]}
  - label: start
    cases:
      stationary: {}
      flow: {stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.1}},
                      {name: develop, until: 2e5}, {name: measure, until: 3e5}]}
seeds: 3
plots:
  - {out: vbar_vs_zeta.png, x: forces.1.zeta, y: v_bar, abs: true, group: [start, tissue.cells]}
  - {out: profiles_ny14.png, profile: true, x: forces.1.zeta, where: ["tissue.cells=[48, 14]", start=stationary]}
