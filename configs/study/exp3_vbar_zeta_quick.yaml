# Quick experiment 3 (docs/model.md) (about 15 minutes on one core): |v_bar| against zeta for 24 x 8 and 24 x 12
# internal channels, stationary start (develop to 3000, measure to 6000) and flow start
# (zeta0 = 0.1 to t = 2000, then the run's zeta to 5000, measure to 8000); row profiles of
# v_x for 24 x 12. One seed.
#   vmflow sweep expand configs/study/exp3_vbar_zeta_quick.yaml -o sweeps/exp3_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp3_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp3_vbar_zeta_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
    - {plugin: profiles, interval: 40, window: measure}
vary:
  - {key: forces.1.zeta, values: [0, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2]}
  - {key: tissue.cells, label: cells, values: [[24, 8], [24, 12]]}
  - label: start
    cases:
      stationary: {stages: [{name: develop, until: 3000}, {name: measure, until: 6000}]}
      flow: {stages: [{name: start_flow, until: 2000, set: {forces.1.zeta: 0.1}},
                      {name: develop, until: 5000}, {name: measure, until: 8000}]}
plots:
  - {out: vbar_vs_zeta.png, x: forces.1.zeta, y: v_bar, abs: true, group: [start, tissue.cells],
     title: "quick: internal, 24 x Ny"}
  - {out: profiles_ny12.png, profile: true, x: forces.1.zeta,
     where: ["tissue.cells=[24, 12]", start=stationary], title: "quick: 24 x 12 row profiles"}
