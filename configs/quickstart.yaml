# Quickstart: a small active channel (24 x 10 cells, zeta = 0.15) with internal
# dissipation. Within t = 100 the chaotic start turns into a flow along the channel; the
# whole run is a few seconds.
# Run:  make run   (or: build/vmflow run configs/quickstart.yaml -o out/quickstart)
# Look: out/quickstart/snapshot_final.png, the frames in out/quickstart/frames/
#       (vmflow movie out/quickstart makes an MP4), out/quickstart/tissue.pvd in ParaView.
vmflow: 1
seed: 42
tissue: {lattice: hexagonal, cells: [24, 10], perturb: 0.1}
boundary: {plugin: channel, ny_includes_wall_rows: true}
forces:
  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.15}
dissipation: {plugin: internal, eta: 1, xi: 1e-5}
integrator: {plugin: euler, dt: 0.01}
t1: {threshold: 0.01, new_length: 0.011}
stages:
  - {name: flow, until: 400}
observers:
  - {plugin: render, interval: 20, colour_by: vx, width: 1000}
  - {plugin: vtk, interval: 100}
  - {plugin: log, interval: 10}
