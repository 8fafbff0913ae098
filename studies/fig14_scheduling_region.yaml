# Paper figure 14 (Goman & Khramtsovsky 1998, section 6): the region S is the domain of attraction
# of the equilibrium at K_beta = 1.8, K_omega = 9 (phi_s = -24 deg) on the (p, beta) section
# through it, traced from a basin map computed here; the medium wing-rock orbit of the outside
# law K_beta = 0.2 is projected on S with its margin to S's boundary, and every one of 100 points
# of that orbit, taken as a 13-state initial condition, must converge to the equilibrium under
# the inside law (K_beta = 1.8).
kind: scheduling
name: fig14_scheduling_region
description: Gain schedule K_beta = 1.8 in S, 0.2 outside (K_omega = 9, phi_s = -24 deg); paper figure 14.
model: fighter
parameters: {phi_s_cmd: -24.0, K_omega: 9.0, K_beta: 0.2, asym_at_beta0: 0.0}
reference_equilibrium: {alpha: 30.0, theta: 10.0, phi_s: -24.0}
schedule: {gain: K_beta, inside: 1.8, outside: 0.2, states: [p, beta]}
region:
  basin:
    attractor: equilibrium
    ranges: {p: [-60.0, 60.0], beta: [-20.0, 20.0]}
    resolution: [30, 30]
    attractors:
      - {name: equilibrium, equilibrium: {}}
      - {name: large orbit, orbit: {beta: 10.0, p: 40.0}, period: 3.5, settle_periods: 60}
outside_attractor: {name: medium orbit (K_beta 0.2), orbit: {beta: 1.0}, period: 3.8, settle_periods: 60}
checks: {orbit_points: 100}
integration: {method: dopri5, rtol: 1.0e-7, atol: 1.0e-9, t_max: 600.0, bound: 1.0e6}
neighbourhoods: {r_max: 0.7}
title: "Figure 14: region S (domain of the equilibrium at K_beta = 1.8) and the medium orbit at K_beta = 0.2"
