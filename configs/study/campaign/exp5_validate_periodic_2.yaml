# Campaign item 4, first step, again (docs/study.md, "The campaign"): is a fast integrator setting
# valid for the periodic tissue of experiment 5? The channel's validation (docs/integrators.md)
# does not carry over by itself: the periodic box has no walls, and its T1 rate differs. A
# 40 x 40 box at the study's zeta = 0.1 with internal dissipation (xi = 1e-5), developed to
# t = 2000 and measured over [2000, 6000] (sampled every 40, a whole number of steps of every
# dt below): C_v(R), C_Q(R), the correlation length and the T1 rate at the study's Euler
# dt = 0.01 against heun at dt = 0.16 and 0.08, three seeds each. About 15 minutes on one core.
# A defect is counted, not fatal, so that a run's measurements are kept either way
# (watchdog_defects in summary.json). exp5_validate_periodic.yaml, the same sweep, ran with
# the campaign's first build (commit 7ef78a1), whose T1 pass left self-intersecting cells
# (in half of the Euler runs' checks); this one runs with the build that keeps every cell
# simple (docs/reliability.md), the build of the 200 x 200 runs.
#   vmflow sweep expand configs/study/campaign/exp5_validate_periodic_2.yaml -o CAMPAIGN/exp5_validate_periodic_2
vmflow_sweep: 1
base: ../../periodic_internal.yaml
set:
  stages: [{name: develop, until: 2000}, {name: measure, until: 6000}]
  checkpoint: {every: 25000}
  watchdog: {on_defect: warn}
  observers:
    - {plugin: log, every: 25000}
    - {plugin: correlations, interval: 40, window: measure, r_max: 20}
    - {plugin: render, interval: 2000, colour_by: vx}
vary:
  - label: method
    cases:
      euler: {integrator: {plugin: euler, dt: 0.01}}
      heun0.16: {integrator: {plugin: heun, dt: 0.16}}
      heun0.08: {integrator: {plugin: heun, dt: 0.08}}
seeds: 3
plots:
  - {out: correlations.png, corr: true, group: method, title: "40 x 40 periodic, zeta = 0.1, internal"}
