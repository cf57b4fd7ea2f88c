vmflow_sweep: 1
base: ../channel_mixed.yaml
set:
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
vary:
  - {key: dissipation.xi, logrange: [1e-5, 1, 11]}
  - {key: forces.1.zeta, values: [0.05, 0.1, 0.15, 0.2]}
  - {key: tissue.cells, label: cells, values: [[48, 14]]}
seeds: 3
plots:
  - {out: vbar_vs_xi.png, x: dissipation.xi, y: v_bar, abs: true, group: forces.1.zeta, logx: true}
  - {out: beta_vs_xi.png, x: dissipation.xi, y: msd_beta, group: forces.1.zeta, logx: true}
  - {out: phase.png, phase: true, x: dissipation.xi, group: forces.1.zeta, logx: true}
