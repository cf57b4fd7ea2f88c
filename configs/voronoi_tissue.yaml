# A random start: the Voronoi tessellation of 20 x 20 random points in the periodic box
# (cells of mean area A0 = 1), relaxed by 5 Lloyd iterations, then relaxed mechanically
# at p0 = 3.7. relax: 0 gives the Poisson-Voronoi tissue (about 30% hexagons), larger
# relax a more regular one (docs/stochastic.md). The points follow the run's seed.
# Run:  build/vmflow run configs/voronoi_tissue.yaml -o out/voronoi
vmflow: 1
seed: 11
tissue: {lattice: voronoi, cells: [20, 20], relax: 5, perturb: 0}
boundary: {plugin: periodic}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 3.7}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 0.01}
t1: {threshold: 0.01, new_length: 0.011}
# a random start has junctions far shorter than the T1 threshold, which the first steps
# flip at once; the T1 pass keeps every cell simple through them (docs/physics.md; none in
# 4 seeds, a check every 10 steps): the watchdog's default, a defect stops the run. At
# p0 = 3.85 or 4, or relax: 0, the first time unit does fold cells, and the watchdog says
# whether the step or the start did it (docs/reliability.md, "The step, the forces or the
# start")
watchdog: {every: 100}
stages:
  - {name: relax, until: 50}
observers:
  - {plugin: render, interval: 10, colour_by: perimeter, width: 600, directors: false}
  - {plugin: log, interval: 5}
