# Issue 23's check that the T1 pass's changes leave the physics as it was (docs/physics.md,
# "Experiment 1 at full length, before and after"), for experiment 1's internal half at the
# study's own step: the 48 x 14 channel at zeta = 0.1, internal dissipation (eta = 1,
# xi = 1e-5), Euler dt = 0.01, developed to 1e5 and measured over [1e5, 2e5], 3 seeds
# (docs/model.md). The runs at heun 0.16 are in docs/physics.md already; these are the
# study's Euler protocol, 2e7 steps a run (docs/results.md has seed 1 before, with an older
# build).
# This file runs with the current build ("after"); exp1_internal_euler_before.yaml is the
# same sweep expanded from a checkout of commit 7ef78a1 with that commit's build.
#   vmflow sweep expand configs/study/campaign/exp1_internal_euler.yaml -o CAMPAIGN/exp1_internal_euler
vmflow_sweep: 1
base: ../../channel_internal.yaml
set:
  dissipation: {plugin: internal, eta: 1, xi: 1e-5}
  integrator: {plugin: euler, dt: 0.01}
  checkpoint: {every: 200000}
  stages: [{name: develop, until: 1e5}, {name: measure, until: 2e5}]
  observers:
    - {plugin: log, every: 200000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: angles, interval: 500, window: measure}
    - {plugin: profiles, interval: 500, window: measure}
    - {plugin: render, interval: 1e5, colour_by: vx}
vary:
  - {key: forces.1.zeta, values: [0.1]}
seeds: 3
plots:
  - {out: msd.png, msd: true, title: "48 x 14, zeta = 0.1, internal, Euler 0.01, to 2e5"}
