vmflow_sweep: 1
base: ../flow_start.yaml
set:
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: profiles, interval: 500, window: measure}
vary:
  - {key: forces.1.zeta, values: [0.1, 0.2]}
  - label: case
    cases:
      p0_1: {forces.0.p0: 1,
             stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.45}},
                      {name: develop, until: 2e5}, {name: measure, until: 3e5}]}
      p0_4: {forces.0.p0: 4,
             stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.1}},
                      {name: develop, until: 2e5}, {name: measure, until: 3e5}]}
      substrate_from_flow:
        stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.1}},
                 {name: develop, until: 2e5, set: {dissipation: {plugin: substrate, xi: 1}}},
                 {name: measure, until: 3e5, set: {dissipation: {plugin: substrate, xi: 1}}}]
seeds: 3
plots:
  - {out: beta.png, x: forces.1.zeta, y: msd_beta, group: case}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: case}
