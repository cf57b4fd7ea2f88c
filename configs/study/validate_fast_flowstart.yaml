# The flow-start protocol of the validation in validate_fast.yaml: internal dissipation at
# zeta0 = 0.1 to t = 3000, then substrate friction, developed to 6000 and measured over
# [6000, 9000]; Euler dt = 0.01 against heun dt = 0.16 throughout, against configs/flow_start.yaml's
# default (heun 0.16, then Euler under substrate friction) and heun 0.16 then 0.04; three seeds.
#   vmflow sweep expand configs/study/validate_fast_flowstart.yaml -o sweeps/validate_fast_flowstart
vmflow_sweep: 1
base: ../flow_start.yaml
set:
  stages.0.until: 3000
  stages.1.until: 6000
  stages.2.until: 9000
  observers:
    - {plugin: log, every: 1000000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
    - {plugin: angles, interval: 40, window: measure}
    - {plugin: profiles, interval: 40, window: measure}
vary:
  - label: scene
    cases:
      flow_start: {}
  - label: method
    cases:
      euler: {integrator: {plugin: euler, dt: 0.01}}
      heun:
        integrator: {plugin: heun, dt: 0.16}
        stages.1.set.integrator: {plugin: heun, dt: 0.16}
        stages.2.set.integrator: {plugin: heun, dt: 0.16}
      # the default of configs/flow_start.yaml: heun 0.16 while internal, the study's Euler
      # under substrate friction
      heun0.16_euler:
        integrator: {plugin: heun, dt: 0.16}
        stages.1.set.integrator: {plugin: euler, dt: 0.01}
        stages.2.set.integrator: {plugin: euler, dt: 0.01}
      # heun 0.16 while internal, heun 0.04 under substrate friction
      heun0.16_0.04:
        integrator: {plugin: heun, dt: 0.16}
        stages.1.set.integrator: {plugin: heun, dt: 0.04}
        stages.2.set.integrator: {plugin: heun, dt: 0.04}
seeds: 3
