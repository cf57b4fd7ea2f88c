# Quick experiment 8 (docs/model.md): p0 = 1 and p0 = 4 from the flow start, and substrate from a flow
# configuration, on 24 x 10 channels at zeta = 0.1 and 0.2 (start_flow to 2000, develop to
# 4000, measure to 7000), one seed.
#   vmflow sweep expand configs/study/exp8_p0_flowstart_quick.yaml -o sweeps/exp8_quick
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp8_quick --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp8_p0_flowstart_quick.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../flow_start.yaml
set:
  # zeta = 0.2 at the fast setting folds a cell now and then that no T1 repairs (docs/reliability.md)
  watchdog.on_defect: warn
  tissue.cells: [24, 10]
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 40, window: measure}
    - {plugin: mean_velocity, interval: 40, window: measure}
vary:
  - {key: forces.1.zeta, values: [0.1, 0.2]}
  - label: case
    cases:
      p0_1: {forces.0.p0: 1, integrator: {plugin: euler, dt: 0.01},
             stages: [{name: start_flow, until: 2000, set: {forces.1.zeta: 0.45}},
                      {name: develop, until: 4000}, {name: measure, until: 7000}]}
      p0_4: {forces.0.p0: 4,
             stages: [{name: start_flow, until: 2000, set: {forces.1.zeta: 0.1}},
                      {name: develop, until: 4000}, {name: measure, until: 7000}]}
      substrate_from_flow:
        stages: [{name: start_flow, until: 2000, set: {forces.1.zeta: 0.1}},
                 {name: develop, until: 4000, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}},
                 {name: measure, until: 7000, set: {dissipation: {plugin: substrate, xi: 1},
                                         integrator: {plugin: euler, dt: 0.01}}}]
plots:
  - {out: beta.png, x: forces.1.zeta, y: msd_beta, group: case}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: case}
