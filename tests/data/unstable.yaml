# A step far beyond Euler's stability limit under substrate friction (about 0.28 here):
# the first step moves a vertex further than watchdog.max_move and the run stops there
# (the sample in docs/integrators.md).
vmflow: 1
tissue: {lattice: hexagonal, cells: [24, 10], perturb: 0.1}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.1}
dissipation: {plugin: substrate, xi: 1}
integrator: {plugin: euler, dt: 1.6}
stages:
  - {until: 16}
