# Issue 23's check that the T1 pass's changes leave the physics as it was (docs/physics.md,
# "Experiment 1 at full length, before and after"), for experiment 1's substrate half at the
# length of its protocol: the 48 x 14 channel at zeta = 0.1 under substrate friction, Euler
# dt = 0.01, developed to 3e5 and measured over [3e5, 6e5], 3 seeds (docs/model.md). This file
# is the "before" half: the same sweep as exp1_substrate_full.yaml, expanded in the campaign
# from a checkout of commit 7ef78a1 (the parent of 8f10667, before those changes; its
# channel_internal.yaml lets a run go on past a defect) with that commit's build. A run
# (6e7 steps) took at least 4,637-5,523 s here (docs/study.md's campaign table: that build
# records only its last invocation's time).
#   vmflow sweep expand configs/study/campaign/exp1_substrate_full_before.yaml -o CAMPAIGN/exp1_substrate_full_before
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
