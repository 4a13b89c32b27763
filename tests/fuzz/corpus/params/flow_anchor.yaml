{vehicle: {mass: &m 1.7}, att: {zeta: 0.8, integral_gain: 2}, vm: {x: {mass: *m}}}
