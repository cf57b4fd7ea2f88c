# Quick experiment 10 (docs/model.md): the active stripe in a 24 x 16 passive tissue, widths 4 and 6, develop
# to 2000, profiles over [2000, 5000], one seed.
#   vmflow sweep expand configs/study/exp10_stripe_quick.yaml -o sweeps/exp10_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp10_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp10_stripe_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../stripe.yaml
set:
  tissue.cells: [24, 16]
  stages: [{name: develop, until: 2000}, {name: measure, until: 5000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: profiles, interval: 40, window: measure}
    - {plugin: render, interval: 5000, colour_by: vx}
vary:
  - {key: boundary.width, label: width, values: [4, 6]}
plots:
  - {out: profiles.png, profile: true, x: boundary.width}
