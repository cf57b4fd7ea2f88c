# The substrate-like corners of validate_fast.yaml again, with heun at shorter steps:
# where heun dt = 0.16 disagrees with Euler dt = 0.01 (docs/integrators.md), which dt
# agrees. Three seeds, the same protocol.
#   vmflow sweep expand configs/study/validate_fast_substrate.yaml -o sweeps/validate_fast_substrate
vmflow_sweep: 1
base: ../channel_internal.yaml
set:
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
      xi0.1: {dissipation: {plugin: mixed, eta: 1, xi: 0.1}}
      xi1: {dissipation: {plugin: mixed, eta: 1, xi: 1}}
      substrate: {dissipation: {plugin: substrate, xi: 1}}
  - label: method
    cases:
      heun0.08: {integrator: {plugin: heun, dt: 0.08}}
      heun0.04: {integrator: {plugin: heun, dt: 0.04}}
seeds: 3
