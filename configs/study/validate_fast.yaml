# The validation of the fast integrator setting across the study (docs/integrators.md,
# "The fast setting across the study"): every corner of the study, Euler dt = 0.01 (the
# study's) against heun dt = 0.16, three seeds each, on 48-cell channels developed to
# t = 3000 and measured over [3000, 6000] (sampled every 40: a whole number of steps of
# both dt). About an hour on one core; validate_fast_flowstart.yaml adds the flow-start
# protocol (its stages differ); bench/validate_fast.py makes the table and chart of both.
#   vmflow sweep expand configs/study/validate_fast.yaml -o sweeps/validate_fast
#   snakemake -s workflow/Snakefile --config sweep=sweeps/validate_fast --cores 2
#   /usr/bin/python3 bench/validate_fast.py sweeps/validate_fast sweeps/validate_fast_flowstart
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  stages.0.until: 3000
  stages.1.until: 6000
  observers:
    - {plugin: log, every: 1000000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
    - {plugin: angles, interval: 40, window: measure}
    - {plugin: profiles, interval: 40, window: measure}
vary:
  - label: scene
    cases:
      zeta0.05: {forces.1.zeta: 0.05}
      base: {}
      zeta0.2: {forces.1.zeta: 0.2}
      xi1e-5: {dissipation: {plugin: mixed, eta: 1, xi: 1e-5}}
      xi0.1: {dissipation: {plugin: mixed, eta: 1, xi: 0.1}}
      xi1: {dissipation: {plugin: mixed, eta: 1, xi: 1}}
      substrate: {dissipation: {plugin: substrate, xi: 1}}
      p0_1: {forces.0.p0: 1}
      p0_4: {forces.0.p0: 4}
      ny8: {tissue.cells: [48, 8]}
      ny20: {tissue.cells: [48, 20]}
      stripe:
        tissue.cells: [48, 24]
        boundary: {plugin: stripe, width: 6}
        forces:
          - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: [1, 3.85]}
          - {plugin: active_nematic, zeta: [0, 0.1]}
  - label: method
    cases:
      euler: {integrator: {plugin: euler, dt: 0.01}}
      heun: {integrator: {plugin: heun, dt: 0.16}}
seeds: 3
