[{out: correlations.png, corr: true, group: method, title: "40 x 40 periodic, zeta = 0.1, internal"}]
