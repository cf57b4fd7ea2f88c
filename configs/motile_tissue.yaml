# Self-propelled cells: a periodic 16 x 16 tissue, each cell driven along its own
# polarity (speed v0 = 0.1, rotational diffusion Dr = 1; the active vertex model) under
# substrate friction. At p0 = 3.6 the tissue is arrested (cells rattle in their cages);
# at p0 = 4.0 (--set forces.0.p0=4.0) the same motility makes it flow, and the cells'
# MSD grows linearly at long times (docs/stochastic.md shows both).
# Run:  build/vmflow run configs/motile_tissue.yaml -o out/motile
vmflow: 1
seed: 5
tissue: {lattice: hexagonal, cells: [16, 16], perturb: 0.05}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 3.6}
  - {plugin: self_propulsion, v0: 0.1, Dr: 1, xi: 1}
dissipation: {plugin: substrate, xi: 1}
# one polarity increment per step: heun keeps the angles over its two stages
integrator: {plugin: heun, dt: 0.02}
t1: {threshold: 0.01, new_length: 0.011}
# the T1 pass keeps every cell simple, in the flowing tissue (p0 = 4.0) too (docs/physics.md;
# no defect at p0 = 3.6 in 4 seeds nor at 4.0 in 3, a check every 10 steps): the
# watchdog's default, a defect stops the run
watchdog: {every: 100}
stages:
  - {name: start, until: 20}
  - {name: measure, until: 420}
observers:
  - {plugin: msd, interval: 1, window: measure}
  - {plugin: log, interval: 10}
  - {plugin: render, interval: 100, colour_by: speed, width: 600, directors: false}
