[{out: correlations.png, corr: true, group: [model, box], title: "periodic tissue, zeta = 0.1"}]
