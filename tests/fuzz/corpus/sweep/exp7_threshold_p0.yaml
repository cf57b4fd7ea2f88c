vmflow_sweep: 1
base: ../channel_internal.yaml
set:
  observers:
    - {plugin: log, every: 100000}
    - {plugin: msd, interval: 500, window: measure}
    - {plugin: mean_velocity, interval: 500, window: measure}
vary:
  - {key: forces.0.p0, values: [3.7, 3.8, 3.85, 3.9, 4.0]}
  - {key: forces.1.zeta, range: [0, 0.2, 9]}
  - {key: tissue.cells, label: cells, values: [[48, 8], [48, 14], [48, 20]]}
seeds: 2
plots:
  - {out: threshold.png, threshold: true, x: forces.1.zeta, group: [forces.0.p0, tissue.cells]}
  - {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: [forces.0.p0],
     where: ["tissue.cells=[48, 14]"]}
