# The study's channel (experiment 1, configs/channel_internal.yaml) from a random tissue:
# 48 x 14 random points between the walls (cells of mean area A0 = 1), relaxed by 5 Lloyd
# iterations, their Voronoi tessellation clipped by the two wall lines. The channel fixes
# the corners on the walls, as it fixes the hexagonal lattice's edge vertices, and applies
# the same wall rules (docs/physics.md, "Channel walls"). perturb: 0 (a Voronoi tissue's
# default, written out): the tessellation is the random start itself.
# The points follow the run's seed (docs/stochastic.md, "Random tissues").
# Run:  build/vmflow run configs/voronoi_channel.yaml -o out/voronoi_channel
vmflow: 1
seed: 1
tissue: {lattice: voronoi, cells: [48, 14], relax: 5, perturb: 0}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
dissipation: {plugin: internal, eta: 1, xi: 1e-5}
# Euler at dt = 0.01, the study's own protocol: heun at dt = 0.16 (channel_internal.yaml's)
# is unstable on the random start's far-from-relaxed cells (the watchdog's move check
# stops it at its first step)
integrator: {plugin: euler, dt: 0.01}
t1: {threshold: 0.01, new_length: 0.011}
# the T1 pass keeps every cell simple here too (a check every 10 steps: seeds 1-3 to
# t = 100 and seed 1 to t = 1000, no defect; under substrate friction seed 2 to t = 200,
# none either; docs/reliability.md, docs/stochastic.md), so the watchdog keeps its
# default, on_defect: stop. At zeta = 0.2 a wall cell the tessellation left a narrow base
# on the wall (seed 3) is folded by the activity (docs/reliability.md, "The step, the
# forces or the start")
watchdog: {every: 100}
stages:
  - {name: develop, until: 1e5}
  - {name: measure, until: 2e5}
observers:
  - {plugin: log, interval: 100}
  - {plugin: msd, interval: 500, window: measure}
  - {plugin: mean_velocity, interval: 500, window: measure}
  - {plugin: profiles, interval: 500, window: measure}
  - {plugin: render, interval: 1000, colour_by: vx}
