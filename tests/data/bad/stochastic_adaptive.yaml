# expect: FILE:9:22: error: integrator.plugin: bs32 adapts its step, which a stochastic force cannot follow: forces[1] (plugin brownian, 
# expect: FILE:8:14) draws noise once per step; use a fixed-step integrator (euler, heun or rk4) with it
vmflow: 1
tissue: {lattice: hexagonal, cells: [6, 6]}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter}
  - {plugin: brownian, T: 0.01}
integrator: {plugin: bs32}
dissipation: {plugin: substrate}
stages: [{until: 1}]
