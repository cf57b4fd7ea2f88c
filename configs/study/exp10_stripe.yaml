# experiment 10 (docs/model.md): a stripe of soft active cells (p0 = 3.85, zeta = 0.1) in a passive solid
# tissue (p0 = 1), internal dissipation, 48 x 24 periodic: velocity and director (Q)
# row profiles averaged over [1e5, 2e5], 3 seeds.
#   vmflow sweep expand configs/study/exp10_stripe.yaml -o sweeps/exp10
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp10 --cores 2
# Integrator: the study's Euler dt = 0.01 (the periodic tissue's fast setting is not
# validated yet: docs/integrators.md).
vmflow_sweep: 1
base: ../stripe.yaml
set:
  observers:
    - {plugin: log, every: 100000}
    - {plugin: profiles, interval: 500, window: measure}
    - {plugin: render, interval: 50000, colour_by: vx}
vary:
  - {key: boundary.width, label: width, values: [6]}
seeds: 3
plots:
  - {out: profiles.png, profile: true, x: boundary.width}
