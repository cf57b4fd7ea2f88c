vmflow_sweep: 1
base: ../base.yaml
set: {tissue.cells: [12, 6], stages.0.until: 0.05}
vary:
  - key: stages.0.name
    label: "$(touch X1)`touch X2`"
    values: ["$(touch X3)", "; touch X4 | touch X5 'q' \"d\" ../../../up", "\t\n\r"]
  - label: "../../$(touch X6);|"
    cases:
      "a$(touch X7)\ttab\nnl": {forces.1.zeta: 0.05}
      "../../b `touch X8`, \"q\"": {forces.1.zeta: 0.1, dissipation: {plugin: substrate}}
      ".hidden": {}
combine: cross
plots: [{out: fig.png, x: forces.1.zeta, title: "$(touch X9)", where: [a, b]}, {out: ../x.png}]
