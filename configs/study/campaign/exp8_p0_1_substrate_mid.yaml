# Campaign item 3, continued (docs/study.md, "The campaign"): experiment 8's solid channel,
# p0 = 1, at two more activities inside the range where its tissue lasts under substrate
# friction. exp8_p0_1_substrate's zeta = 0.6 and 1.0 runs stop at the watchdog within 5 to
# 2,700 time units of the switch to substrate friction: the cells collapse into triangles
# and rosettes of short junctions (~160 T1s a step), a fold the T1 rule cannot undo and
# that a step 16 times smaller makes as well (docs/study.md, "Experiment 8"). zeta = 0.2
# and 0.45 (0.45 from the flow start of seeds 1 and 2: 2,000 time units, no defect) with
# 0.1 and 0.3 give four activities below 0.6. The same protocol: internal dissipation at
# zeta0 = 0.45 to 1e5 (the flow start for p0 = 1), then substrate friction (xi = 1) at the
# run's zeta to 2e5, measured over [2e5, 3e5], Euler dt = 0.01, 2 seeds: 4 runs of about
# 3 to 4 core-hours each (the flow start ~1.5-2 h, the substrate half ~1-2 h at the
# measured 3,000 steps/s for zeta = 0.45).
#   vmflow sweep expand configs/study/campaign/exp8_p0_1_substrate_mid.yaml -o CAMPAIGN/exp8_p0_1_substrate_mid
vmflow_sweep: 1
base: ../../flow_start.yaml
set:
  forces.0.p0: 1
  integrator: {plugin: euler, dt: 0.01}
  checkpoint: {every: 200000}
  stages:
    - {name: start_flow, until: 1e5, set: {forces.1.zeta: 0.45}}
    - {name: develop, until: 2e5, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}}
    - {name: measure, until: 3e5, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}}
  observers:
    - {plugin: log, every: 200000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: angles, interval: 500, window: measure}
    - {plugin: profiles, interval: 500, window: measure}
    - {plugin: render, interval: 1e5, colour_by: vx}
vary:
  - {key: forces.1.zeta, values: [0.2, 0.45]}
seeds: 2
plots:
  - {out: beta.png, x: forces.1.zeta, y: msd_beta}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true}
