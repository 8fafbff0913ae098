# Section 4: interconnection laws of a fast coordinated roll on the fifth-order roll-coupling model
# (eq. 4.1; V = 200 m/s, no gravity or spiral motion): alpha held at 10 deg, sideslip at 0, roll rate
# demanded from 0 to 400 deg/s (the paper: 0 to 150); unknowns q, r and the stabilator, aileron and rudder; the differential
# stabilator is held at 0 (four controls for five equations with three states fixed: one is held).
# Limits are detected (LIM), not imposed: beyond a LIM point the law needs more than the surface gives.
kind: interconnection
name: fast_roll_interconnection
description: fighter_rollcoupling, stabilator-aileron-rudder laws of a coordinated roll at alpha = 10 deg.
model: fighter_rollcoupling
parameters: {eta: 0.0}
demand: {alpha: 10.0, beta: 0.0, p: [0.0, 400.0]}
unknowns: [q, r, phi_s, da, dr]
guess: {q: 0.0, r: 0.0, phi_s: -5.0, da: 0.0, dr: 0.0}
limits: {phi_s: [-25.0, 10.0], da: [-21.5, 21.5], dr: [-30.0, 30.0]}
continuation: {ds: 0.01, ds_max: 0.05, max_points: 2000}
plot:
  title: "Fast roll at alpha = 10 deg, beta = 0: interconnection laws (fifth-order model)"
