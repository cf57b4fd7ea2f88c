[{out: msd.png, msd: true, title: "48 x 14, zeta = 0.1, internal, Euler 0.01, to 2e5"}]
