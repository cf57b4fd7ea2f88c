# experiment 8 (docs/model.md): p0 = 1 (solid) and p0 = 4 (fluid) channels with internal dissipation, each from
# the flow start (zeta0 = 0.45 for p0 = 1, 0.1 for p0 > 3.8; docs/model.md, "Protocol"), and the substrate
# model started from a flow configuration (flow_start.yaml), at zeta = 0.1 and 0.2, 48 x 14,
# 3 seeds: 3 x 2 x 3 = 18 runs.
#   vmflow sweep expand configs/study/exp8_p0_flowstart.yaml -o sweeps/exp8
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp8 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp8_p0_flowstart.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../flow_start.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
    - {plugin: profiles, interval: 500, window: measure}
vary:
  - {key: forces.1.zeta, values: [0.1, 0.2]}
  - label: case
    cases:
      p0_1: {forces.0.p0: 1, integrator: {plugin: euler, dt: 0.01},
             stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.45}},
                      {name: develop, until: 2e5}, {name: measure, until: 3e5}]}
      p0_4: {forces.0.p0: 4,
             stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.1}},
                      {name: develop, until: 2e5}, {name: measure, until: 3e5}]}
      substrate_from_flow:
        stages: [{name: start_flow, until: 1e5, set: {forces.1.zeta: 0.1}},
                 {name: develop, until: 2e5, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}},
                 {name: measure, until: 3e5, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}}]
seeds: 3
plots:
  - {out: beta.png, x: forces.1.zeta, y: msd_beta, group: case}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: case}
