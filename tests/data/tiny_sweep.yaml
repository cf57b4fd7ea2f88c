# The tiny sweep of tests/sweep.sh and tests/slurm.sh: 2 activities x 2 seeds on a 12 x 6
# channel, a few hundred steps each.
vmflow_sweep: 1
base: ../../configs/channel_internal.yaml
set: {tissue.cells: [12, 6], stages.0.until: 2, stages.1.until: 5,
      integrator: {plugin: euler, dt: 0.01},
      observers: [{plugin: msd, interval: 0.5, window: measure},
                  {plugin: mean_velocity, interval: 0.5, window: measure}]}
vary:
  - {key: forces.1.zeta, values: [0.05, 0.1]}
seeds: 2
