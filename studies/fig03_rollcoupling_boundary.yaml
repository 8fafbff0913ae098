# Figure 3 of Goman & Khramtsovsky (1998), roll coupling: the critical region of the fifth-order
# model (eq. 4.1, fighter_rollcoupling: V = 200 m/s, no gravity, altitude 3000 m) in the plane
# of the aileron and the mean stabilator. Along the aileron at fixed stabilator the steady roll
# rate folds twice per roll direction (studies/fig03_rollcoupling.yaml at phi_s = -5 deg: LP at
# da = -7.01 and -3.61 deg); the fold curves below are those folds followed in (da, phi_s), one per
# roll direction. They meet at a cusp (CP, near phi_s = -7.4, da = -9.0 deg); between the two
# branches of a fold curve the slow roll, an unstable middle state and the fast autorotation
# coexist: a larger aileron jumps to autorotation, and for phi_s above about -3.5 deg the
# autorotation survives the release of the aileron. The surface figure draws the steady roll rate
# p of every equilibrium over the plane (lines along da at 15 stabilator values), the fold
# curves lifted onto it, and the number of equilibria (1 or 3) shaded in the plane.
kind: boundary
name: fig03_rollcoupling_boundary
description: Built-in fighter, fifth-order roll-coupling model, fold curves and the roll-rate surface over (da, phi_s) (paper figure 3).
model: fighter_rollcoupling
parameters: {phi_s: -5.0, da: 0.0, V: 200.0}
plane:
  x: {parameter: da, range: [-20.0, 20.0]}
  y: {parameter: phi_s, range: [-12.0, 2.0]}
curves:
  - id: fold_left
    type: fold
    start:
      line: {parameter: da, at: -5.0, range: [-20.0, 0.0], start_value: 0.0, direction: down,
             state: {alpha: 11.0, beta: 0.0, p: 0.0, q: 0.0, r: 0.0}, ds: 0.002, ds_max: 0.01, max_points: 4000}
      pick: LP1
    ds: 0.002
    ds_max: 0.01
    max_points: 3000
  - id: fold_right
    type: fold
    start:
      line: {parameter: da, at: -5.0, range: [0.0, 20.0], start_value: 0.0, direction: up,
             state: {alpha: 11.0, beta: 0.0, p: 0.0, q: 0.0, r: 0.0}, ds: 0.002, ds_max: 0.01, max_points: 4000}
      pick: LP1
    ds: 0.002
    ds_max: 0.01
    max_points: 3000
surface:
  state: p
  lines: 15
  start: {alpha: 11.0, beta: 0.0, p: 0.0, q: 0.0, r: 0.0}
  start_value: 0.0  # the symmetric (non-rolling) equilibrium at da = 0; each line goes both ways
  ds: 0.002
  ds_max: 0.01
  max_points: 6000
plot:
  title: "Fig. 3: roll coupling, fifth-order model, fold curves in (da, phi_s)"
