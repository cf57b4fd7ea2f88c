# A thermal tissue: a periodic 16 x 16 tissue of passive cells kicked by thermal noise
# (brownian, T in energy units) with mixed friction, so that the fluctuation-dissipation
# relation holds with substrate and internal friction together. At p0 = 3.7 the tissue is
# a solid: cells rattle in their cages (the MSD levels off); at p0 = 3.9 (--set
# forces.0.p0=3.9) the same noise lets cells exchange neighbours and the MSD grows
# (docs/stochastic.md shows both).
# Run:  build/vmflow run configs/thermal_tissue.yaml -o out/thermal
vmflow: 1
seed: 7
tissue: {lattice: hexagonal, cells: [16, 16], perturb: 0.05}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 3.7}
  - {plugin: brownian, T: 0.01}
dissipation: {plugin: mixed, xi: 1, eta: 1}
# one noise increment per step: heun is then the stochastic Heun scheme (weak order 2)
integrator: {plugin: heun, dt: 0.02}
t1: {threshold: 0.01, new_length: 0.011}
# the T1 pass keeps every cell simple, in the fluid tissue (p0 = 3.9) too (docs/physics.md;
# no defect at p0 = 3.7 in 4 seeds nor at 3.9 in 3, a check every 10 steps): the
# watchdog's default, a defect stops the run
watchdog: {every: 100}
stages:
  - {name: equilibrate, until: 20}
  - {name: measure, until: 220}
observers:
  - {plugin: msd, interval: 1, window: measure}
  - {plugin: log, interval: 10}
  - {plugin: render, interval: 50, colour_by: perimeter, width: 600, directors: false}
