# The law of studies/scheduling_global_check.yaml (paper section 6: K_beta = 1.8 in S, 0.2 outside,
# S the polygon traced by fig14) with one change of design: a hysteresis band of 3 (deg, deg/s)
# inside S, so the inside law is switched in only 3 units inside S's boundary (and out at the
# boundary), and a longer t_max (the inside law's equilibrium decays with Re lambda = -0.0088 1/s).
# Without the band the loop keeps switching around S's boundary (scheduling_global_check fails);
# with it every map node and every random start converges (measured: 256/256, 400/400, slowest
# 143 s on the flow-map certified neighbourhood (686 s on the Lyapunov ellipsoid alone), at most
# 11 switches; about 100 s warm at load 11.5).
kind: scheduling
name: scheduling_global_check_hysteresis
description: Global check of K_beta = 1.8 in S / 0.2 outside with a 3-unit hysteresis band inside S (K_omega = 9, phi_s = -24 deg).
model: fighter
parameters: {phi_s_cmd: -24.0, K_omega: 9.0, K_beta: 0.2, asym_at_beta0: 0.0}
reference_equilibrium: {alpha: 30.0, theta: 10.0, phi_s: -24.0}
schedule: {gain: K_beta, inside: 1.8, outside: 0.2, states: [p, beta], hysteresis: 3.0, max_switches: 200}
region:
  polygon:
    - [-2.068965517, -6.896551724]
    - [10.34482759, -5.517241379]
    - [20.68965517, -2.068965517]
    - [20.68965517, 2.068965517]
    - [16.55172414, 4.827586207]
    - [6.206896552, 6.896551724]
    - [-10.34482759, 5.517241379]
    - [-20.68965517, 2.068965517]
    - [-20.68965517, -2.068965517]
    - [-2.068965517, -6.896551724]
checks:
  orbit_points: 0
  map: {ranges: {p: [-60.0, 60.0], beta: [-20.0, 20.0]}, resolution: [16, 16]}
  ensemble:
    starts: 400
    box: {beta: 20.0, p: 60.0, r: 20.0, phi: 30.0, alpha: 10.0, q: 10.0}
    seed: 1
    kept: 20
    excursion_sample: 60
integration: {method: dopri5, rtol: 1.0e-7, atol: 1.0e-9, t_max: 1500.0, bound: 1.0e6}
neighbourhoods: {r_max: 0.7}
title: "Scheduled loop K_beta(p, beta), hysteresis band 3 inside S: global check"
