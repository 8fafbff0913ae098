# Figure 3 of Goman & Khramtsovsky (1998), roll coupling: equilibria of the fifth-order model
# (eq. 4.1, fighter_rollcoupling: V = 200 m/s constant, no gravity, altitude 3000 m) along the
# aileron at mean stabilator phi_s = -5 deg. The steady roll rate folds twice for each roll
# direction: LP at da = -7.01 deg (p = 38.8 deg/s; a larger aileron jumps to the fast-rolling
# autorotation, p = 87 deg/s after the jump) and LP at da = -3.61 deg (p = 69.9 deg/s; releasing
# the aileron below it returns to the slow branch); mirror-symmetric for da > 0. Between the two
# folds the slow roll, an unstable middle state and the fast autorotation coexist: the critical
# region. Its fold curves in (phi_s, da) meet at a cusp at phi_s = -7.44, da = -9.00 deg and, for
# phi_s > -3.5 deg, the autorotation survives the release of the aileron (da = 0): at phi_s = 0 a
# stable autorotation at p = 129 deg/s. Fold curves and cusp: krit_cli.models.fighter_tuning
# (rollcoupling_fold_curve), tests/test_fig03_rollcoupling.py.
kind: continuation
name: fig03_rollcoupling
description: Built-in fighter, fifth-order roll-coupling model, equilibria vs aileron at phi_s = -5 deg (paper figure 3).
model: fighter_rollcoupling
parameters:
  phi_s: -5.0
  da: 0.0
  V: 200.0
continuation:
  parameter: da
  range: [-30.0, 30.0]
  direction: both
  ds: 0.002
  ds_max: 0.01
  max_points: 4000
start:
  state: {alpha: 11.0, beta: 0.0, p: 0.0, q: 0.0, r: 0.0}
plot:
  states: [p, alpha, beta]
  title: "Fighter, fifth-order model: equilibria vs aileron at phi_s = -5 deg, figure 3"
