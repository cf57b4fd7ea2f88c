# The kill-and-resume test (tests/resume.sh): every observer, T1 log, thermal noise, motility,
# checkpoints often.
vmflow: 1
seed: 4
tissue: {lattice: hexagonal, cells: [12, 8], perturb: 0.1}
boundary: {plugin: channel}
forces:
  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}
  - {plugin: active_nematic, zeta: 0.15}
  - {plugin: brownian, T: 0.001}  # stochastic forces: their noise resumes bit for bit
  - {plugin: self_propulsion, v0: 0.02, Dr: 0.5}
dissipation: {plugin: internal}
integrator: {plugin: euler, dt: 0.01}
t1: {log: true}
checkpoint: {every: 300}
watchdog: {every: 50, on_defect: warn}
stages: [{name: develop, until: 50}, {name: measure, until: 250}]
observers:
  - {plugin: log, every: 100, timing: false}
  - {plugin: msd, interval: 1, window: measure}
  - {plugin: mean_velocity, interval: 1, window: measure}
  - {plugin: angles, interval: 1, window: measure}
  - {plugin: profiles, interval: 1, window: measure}
  - {plugin: correlations, interval: 5, window: measure, r_max: 5}
  - {plugin: render, interval: 20, width: 300, title: resume}  # the same in every folder
  - {plugin: vtk, interval: 20}
  - {plugin: state, every: 5000}
