# Figure 6 of Goman & Khramtsovsky (1998): wing rock of the built-in fighter. Equilibria vs the
# mean stabilator phi_s (aileron = rudder = 0, asymmetry at beta = 0 removed) and the amplitudes
# (max / min over the orbit) of the two families of closed orbits born at the Hopf points:
# family one at H1 (subcritical, small) and family two at H2 (supercritical, large).
# Solid: stable orbits, dashed: unstable. Paper: family one stable for -23.4 <= phi_s <= -20.5 deg,
# family two for -30.5 <= phi_s <= -21.5 deg. In this model the two families are connected by a
# branch of unstable "medium" orbits between their folds of cycles (about -23.57 and -21.50 deg), so
# each family, continued far enough, runs into the other (family one passes its folds and ends on
# the large orbits, drawn over by family two); max_points = 300 lets family two run through its fold at
# -21.50 deg (orbit 283) onto the medium orbits; ds_max = 0.15 keeps the steps before that fold small
# (at 0.2 the beta amplitude jumps 2.3 deg in one step). max_newton_iter = 5 keeps the corrector from
# jumping between families at the folds.
kind: continuation
name: fig06_wing_rock
description: Built-in fighter (fighter_open), wing-rock orbit families from H1 and H2 vs mean stabilator (paper figure 6).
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
  from_hopf: [H1, H2]
  range: [-31.0, -19.5]
  ntst: 30
  ncol: 4
  amplitude: 2.0e-3
  ds: 0.02
  ds_max: 0.15
  max_newton_iter: 5
  max_points: 300
  period_max: 60.0
plot:
  states: [p, beta, alpha]
  projections: [[beta, alpha], [beta, p]]
  title: "Fighter: wing rock, equilibria and closed-orbit amplitudes vs mean stabilator, figure 6"
