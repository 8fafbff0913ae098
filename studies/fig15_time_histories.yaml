# Paper figure 15 (Goman & Khramtsovsky 1998): time histories of the closed loop,
# (a) the medium limit cycle and (b) the large limit cycle at K_beta = 1.0, K_omega = 9,
# (c) the scheduled law K_beta = 1.8 in S / 0.2 outside from starts on both cycles (S: the polygon
# traced by studies/fig14_scheduling_region.yaml, copied as in scheduling_global_check.yaml).
# Each cycle is reached by settling 300 s from a state near it at K_beta = 1.0.
kind: scheduling
name: fig15_time_histories
description: Figure 15 time histories (beta, p, eta), K_omega = 9, phi_s = -24 deg.
model: fighter
parameters: {phi_s_cmd: -24.0, K_omega: 9.0, K_beta: 0.2, asym_at_beta0: 0.0}
reference_equilibrium: {alpha: 30.0, theta: 10.0, phi_s: -24.0}
schedule: {gain: K_beta, inside: 1.8, outside: 0.2, states: [p, beta], max_switches: 2000}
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
checks: {orbit_points: 0}
time_histories:
  window: 60.0
  samples: 3001
  states: [beta, p, eta]
  cases:
    - {label: "(a) medium cycle, K_beta = 1.0", state: {beta: 1.0}, parameters: {K_beta: 1.0}, settle: 300}
    - {label: "(b) large cycle, K_beta = 1.0", state: {beta: 10.0, p: 40.0}, parameters: {K_beta: 1.0}, settle: 300}
    - {label: "(c) scheduled, from the medium cycle", from_case: 0, scheduled: true}
    - {label: "(c) scheduled, from the large cycle", from_case: 1, scheduled: true}
integration: {method: dopri5, rtol: 1.0e-8, atol: 1.0e-10, t_max: 600.0, bound: 1.0e6}
neighbourhoods: {r_max: 0.7}
