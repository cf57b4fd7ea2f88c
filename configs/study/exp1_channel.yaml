# experiment 1 (docs/model.md): a 48 x 14 channel at zeta = 0.1, substrate friction against internal dissipation,
# each with the study's protocol (internal: develop to 1e5, measure to 2e5; substrate: 3e5 and
# 6e5), 3 seeds. Snapshots with directors (render), v_x plaquette maps (profiles), MSD, beta.
#   vmflow sweep expand configs/study/exp1_channel.yaml -o sweeps/exp1
#   snakemake -s workflow/Snakefile --config sweep=sweeps/exp1 --cores 2
# Integrators: heun dt = 0.16 while the dissipation is internal, heun 0.04 for mixed, the
# study's Euler dt = 0.01 under substrate friction (docs/integrators.md, "The fast setting
# across the study"). The study's Euler protocol for every run is one flag away:
#   vmflow sweep expand configs/study/exp1_channel.yaml -o DIR --set 'integrator={plugin: euler, dt: 0.01}'
vmflow_sweep: 1
base: ../channel_internal.yaml
vary:
  - label: model
    cases:
      substrate: {dissipation: {plugin: substrate, xi: 1},
                  integrator: {plugin: euler, dt: 0.01},
                  stages: [{name: develop, until: 3e5}, {name: measure, until: 6e5}]}
      internal: {dissipation: {plugin: internal, eta: 1, xi: 1e-5}}
seeds: 3
plots:
  - {out: msd.png, msd: true, group: model, title: "48 x 14, zeta = 0.1"}
