# Figure 8 of Goman & Khramtsovsky (1998): projections on (beta, alpha) and (beta, p) of the closed
# orbits of family two, born supercritically at H2, over the paper's range -30.5 <= phi_s <= -21.5 deg
# (orbits.range stops the family at -21.6 deg, just before its fold of cycles at -21.50 deg where
# the large stable orbits turn into unstable medium orbits). Solid: stable orbits, dashed: unstable.
kind: continuation
name: fig08_family_two
description: Built-in fighter (fighter_open), closed orbits of family two (from H2) projected on (beta, alpha) and (beta, p) (paper figure 8).
model: fighter_open
parameters:
  phi_s: -15.0
  da: 0.0
  dr: 0.0
  eta: 0.0
  thrust: 40000.0
  altitude: 3000.0
  asym_at_beta0: 0.0
continuation:
  parameter: phi_s
  range: [-33.0, -15.0]
  direction: down
  ds: 0.01
  ds_max: 0.02
  max_points: 1500
branch_switching: {enabled: false}
start:
  state: {alpha: 24.0, beta: 0.0, p: 0.0, q: 0.0, r: 0.0, V: 80.0, theta: 10.0, phi: 0.0}
orbits:
  from_hopf: [H2]
  range: [-31.0, -21.6]
  ntst: 30
  ncol: 4
  amplitude: 2.0e-3
  ds: 0.02
  ds_max: 0.15
  max_newton_iter: 5
  max_points: 320
  profiles_every: 10
  period_max: 60.0
plot:
  states: [p, beta, alpha]
  projections: [[beta, alpha], [beta, p]]
  max_orbits_drawn: 25
  title: "Fighter: wing rock family two (from H2), figure 8"
