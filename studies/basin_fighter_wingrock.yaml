# Paper figure 11 (Goman & Khramtsovsky 1998): domains of attraction of the closed-loop
# fighter at stabilator -24 deg, K_beta = 1.0, K_omega = 9 (eta = K_beta beta - K_omega r_w b/2V,
# |eta| <= 5 deg), cross-section in (p, beta) through the symmetric equilibrium. Expected: two
# attractors, the medium wing-rock orbit and the large one (docs/aircraft.md: A_beta 1.4 deg,
# period 3.7 s and 9.9 deg, 3.5 s); the equilibrium is oscillatory unstable. The two orbits
# are listed (states near them; unlisted states from the reference equilibrium): discovery on a
# 5 x 5 sub-grid finds only the large one (its only sample inside the medium orbit's domain is
# the unstable equilibrium itself). Measured (30 x 30, t_max 600 s, about 45 s on 2 cores):
# medium orbit T = 3.707 s, 11 % of the nodes (101), in a central region; large orbit T = 3.515 s,
# 89 % (799) (before step 8 of the tuning log, cld3 = 0.14, cld3_a = -0.14: 117 / 783 nodes, T = 3.540 s).
kind: basin
name: basin_fighter_wingrock
description: Closed-loop fighter, phi_s = -24 deg, K_beta = 1, K_omega = 9 (paper figure 11).
model: fighter
parameters:
  phi_s_cmd: -24.0
  K_beta: 1.0
  K_omega: 9.0
  asym_at_beta0: 0.0
section:
  axes: [p, beta]
  ranges: {p: [-60.0, 60.0], beta: [-20.0, 20.0]}
  resolution: [30, 30]
  reference_equilibrium: {alpha: 30.0, theta: 10.0, phi_s: -24.0}
attractors:
  - name: medium orbit
    orbit: {beta: 1.0}
    period: 3.8
    settle_periods: 60
  - name: large orbit
    orbit: {beta: 10.0, p: 40.0}
    period: 3.5
    settle_periods: 60
integration:
  method: dopri5
  rtol: 1.0e-7
  atol: 1.0e-9
  t_max: 600.0
  bound: 1.0e6  # |state| limit in internal units: thrust T is about 4e4 N
plot:
  title: "Closed loop, phi_s = -24 deg, K_beta = 1.0, K_omega = 9: domains of attraction in (p, beta)"
  style: markers
