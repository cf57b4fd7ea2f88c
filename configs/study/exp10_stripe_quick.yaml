# Quick SPEC 7.10: the active stripe in a 24 x 16 passive tissue, widths 4 and 6, develop
# to 2000, profiles over [2000, 5000], one seed.
#   vmflow sweep expand configs/study/exp10_stripe_quick.yaml -o sweeps/exp10_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp10_quick --cores 2
vmflow_sweep: 1
base: ../stripe.yaml
set:
  tissue.cells: [24, 16]
  stages: [{name: develop, until: 2000}, {name: measure, until: 5000}]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: profiles, interval: 50, window: measure}
    - {plugin: render, interval: 5000, colour_by: vx}
vary:
  - {key: boundary.width, label: width, values: [4, 6]}
plots:
  - {out: profiles.png, profile: true, x: boundary.width}
