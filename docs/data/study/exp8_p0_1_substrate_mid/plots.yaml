[{out: beta.png, x: forces.1.zeta, y: msd_beta}, {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true}]
