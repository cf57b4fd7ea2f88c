# Campaign item 3 (docs/study.md, "The campaign"): experiment 8's solid channel, p0 = 1, with
# substrate friction from the flow start: internal dissipation at zeta0 = 0.45 to 1e5 (the
# flow start for p0 = 1), then substrate friction (xi = 1) at the run's zeta to 2e5 and
# measured over [2e5, 3e5]. Four activities meant to span the solid's transition to motion
# (the quick run did not move at 0.45), 2 seeds: 8 runs at the study's Euler dt = 0.01 (heun
# is not validated under substrate friction nor at p0 = 1, docs/integrators.md), ~25 minutes each.
#   vmflow sweep expand configs/study/campaign/exp8_p0_1_substrate.yaml -o CAMPAIGN/exp8_p0_1_substrate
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
  - {key: forces.1.zeta, values: [0.1, 0.3, 0.6, 1.0]}
seeds: 2
plots:
  - {out: beta.png, x: forces.1.zeta, y: msd_beta}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true}
