# experiment 6 (docs/model.md): velocity angles |<cos theta>| and <theta~> against zeta, substrate friction
# against internal dissipation, 48 x 14, the study's protocol for each model, 3 seeds.
#   vmflow sweep expand configs/study/exp6_angles_zeta.yaml -o sweeps/exp6
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp6 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp6_angles_zeta.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  observers:
    - {plugin: log, every: 100000}
    - {plugin: angles, interval: 500, window: measure}
    - {plugin: msd, interval: 500, window: measure}
vary:
  - {key: forces.1.zeta, range: [0, 0.2, 9]}
  - label: model
    cases:
      substrate: {dissipation: {plugin: substrate, xi: 1}, integrator: {plugin: euler, dt: 0.01},
                  stages: [{name: develop, until: 3e5}, {name: measure, until: 6e5}]}
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}}
seeds: 3
plots:
  - {out: cos_theta.png, x: forces.1.zeta, y: cos_theta_abs, group: model}
  - {out: theta_folded.png, x: forces.1.zeta, y: theta_folded, group: model}
