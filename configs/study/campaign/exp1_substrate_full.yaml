# Issue 23's check that the T1 pass's changes leave the physics as it was (docs/physics.md,
# "Experiment 1 at full length, before and after"), for experiment 1's substrate half at the
# length of its protocol: the 48 x 14 channel at zeta = 0.1 under substrate friction, Euler
# dt = 0.01, developed to 3e5 and measured over [3e5, 6e5], 3 seeds (docs/model.md). This file
# runs with the current build ("after"); exp1_substrate_full_before.yaml is the same sweep
# expanded from the tree before those changes (commit 7ef78a1) with that tree's build. A run
# (6e7 steps) took 9,098-11,331 s here after (at nice 19, two at a time), at least 4,637-5,523
# s before (docs/study.md's campaign table).
#   vmflow sweep expand configs/study/campaign/exp1_substrate_full.yaml -o CAMPAIGN/exp1_substrate_full
vmflow_sweep: 1
base: ../../channel_internal.yaml
set:
  dissipation: {plugin: substrate, xi: 1}
  integrator: {plugin: euler, dt: 0.01}
  checkpoint: {every: 200000}
  stages: [{name: develop, until: 3e5}, {name: measure, until: 6e5}]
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
  - {out: msd.png, msd: true, title: "48 x 14, zeta = 0.1, substrate, to 6e5"}
