# expect: FILE:15:41: error: integrator.plugin: bs32 adapts its step, which a stochastic force cannot follow: forces[1] (plugin self_propulsion, 
# expect: FILE:10:14) draws noise once per step; use a fixed-step integrator (euler, heun or rk4) with it
# a stage that switches to bs32 is named at the stage's own set, the first stage runs
# euler unrefused
vmflow: 1
tissue: {lattice: hexagonal, cells: [6, 6]}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter}
  - {plugin: self_propulsion, v0: 0.1, Dr: 1}
integrator: {plugin: euler}
dissipation: {plugin: substrate}
stages:
  - {until: 1}
  - {until: 2, set: {integrator.plugin: bs32}}
