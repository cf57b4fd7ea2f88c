[{out: msd.png, msd: true, title: "48 x 14, zeta = 0.1, substrate, to 6e5"}]
