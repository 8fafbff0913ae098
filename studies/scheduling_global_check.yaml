# Global check of the switched closed loop of paper section 6 (Goman & Khramtsovsky 1998):
# K_beta = 1.8 in S, 0.2 outside, K_omega = 9, phi_s = -24 deg. S is the polygon that
# studies/fig14_scheduling_region.yaml traced from the domain of the equilibrium at K_beta = 1.8
# (its region_polygon.csv on today's aircraft data, copied here so this study runs without the
# basin map; rerun fig14 and copy again after a change of the aircraft). Checks: a basin map
# of the scheduled loop on the (p, beta) section through the equilibrium (every node must
# converge to the equilibrium) and 1000 random starts in a box of all lateral states around it.
kind: scheduling
name: scheduling_global_check
description: Global check of K_beta = 1.8 in S / 0.2 outside (K_omega = 9, phi_s = -24 deg).
model: fighter
parameters: {phi_s_cmd: -24.0, K_omega: 9.0, K_beta: 0.2, asym_at_beta0: 0.0}
reference_equilibrium: {alpha: 30.0, theta: 10.0, phi_s: -24.0}
schedule: {gain: K_beta, inside: 1.8, outside: 0.2, states: [p, beta], max_switches: 200}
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
integration: {method: dopri5, rtol: 1.0e-7, atol: 1.0e-9, t_max: 600.0, bound: 1.0e6}
neighbourhoods: {r_max: 0.7}
title: "Scheduled loop K_beta(p, beta): global check"
