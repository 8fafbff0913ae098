# Figure 7 of Goman & Khramtsovsky (1998): projections on (beta, alpha) and (beta, p) of the closed
# orbits of family one, born subcritically at H1 (first unstable, then stable after the fold of
# cycles near -20.5 deg), over the paper's range -23.4 <= phi_s <= -20.5 deg (orbits.range stops the
# family at -23.4 deg, before its second fold at -23.57 deg where it turns into unstable
# medium orbits that join family two). Solid: stable orbits, dashed: unstable; colour: phi_s.
kind: continuation
name: fig07_family_one
description: Built-in fighter (fighter_open), closed orbits of family one (from H1) projected on (beta, alpha) and (beta, p) (paper figure 7).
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
  from_hopf: [H1]
  range: [-23.4, -19.5]
  ntst: 30
  ncol: 4
  amplitude: 2.0e-3
  ds: 0.02
  ds_max: 0.2
  max_newton_iter: 5
  max_points: 200
  profiles_every: 5
  period_max: 60.0
plot:
  states: [p, beta, alpha]
  projections: [[beta, alpha], [beta, p]]
  max_orbits_drawn: 25
  title: "Fighter: wing rock family one (from H1), figure 7"
