[{out: threshold.png, threshold: true, x: forces.1.zeta, group: [forces.0.p0]}, {out: vbar.png, x: forces.1.zeta, y: v_bar, abs: true, group: [forces.0.p0]}]
