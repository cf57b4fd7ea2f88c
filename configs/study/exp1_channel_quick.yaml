# Quick experiment 1 (docs/model.md) (about 2 minutes on one core): a 24 x 10 channel at zeta = 0.1, substrate
# against internal, develop to t = 3000 and measure to 6000 (sampled every 50), 2 seeds.
# The flow of the internal channel is set up by t ~ 3000 at this size.
#   vmflow sweep expand configs/study/exp1_channel_quick.yaml -o sweeps/exp1_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp1_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp1_channel_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  tissue.cells: [24, 10]
  stages: [{name: develop, until: 3000}, {name: measure, until: 6000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
    - {plugin: angles, interval: 40, window: measure}
    - {plugin: profiles, interval: 40, window: measure}
    - {plugin: render, interval: 6000, colour_by: vx}
vary:
  - label: model
    cases:
      substrate: {dissipation: {plugin: substrate, xi: 1}, integrator: {plugin: euler, dt: 0.01}}
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}}
seeds: 2
plots:
  - {out: msd.png, msd: true, group: model, title: "24 x 10, zeta = 0.1 (quick)"}
