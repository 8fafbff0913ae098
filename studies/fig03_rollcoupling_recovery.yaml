# Figure 3: recovery from an autorotational roll (roll coupling at low altitude and high speed) on the
# fifth-order model (eq. 4.1, V = 200 m/s): start at the steady roll of 94.9 deg/s that holds at
# aileron -15 deg, phi_s = 0; stabilator and aileron move by eq. (5.3) (W of eq. 5.1 with the constant
# speed V); the path should meet the fold of the equilibrium surface p(phi_s, da), jump and return
# smoothly to zero rotation. On today's data the roll-coupling model has no fold for da in [-25, 0]
# (docs/aircraft.md): the descent then returns to zero rotation without a jump. Weights 1e-3 on the
# alpha and beta terms: with eq. (5.1) unweighted the alpha term (150x the rotation term here) drives
# alpha down by pitching down, which speeds the roll up (p 95 -> 161 deg/s) into an oscillatory instability.
kind: recovery
name: fig03_rollcoupling_recovery
description: fighter_rollcoupling, recovery from an autorotational roll by eq. (5.3) (figure 3).
model: fighter_rollcoupling
parameters: {phi_s: 0.0, da: -15.0, eta: 0.0, dr: 0.0}
start:
  state: {alpha: 7.87, beta: 5.11, p: 148.2, q: 18.2, r: 19.7}   # where an aileron step to -15 deg settles (tuning.rolling_manoeuvre)
controls:
  phi_s: {min: -25.0, max: 10.0, rate: 0.5}
  da: {min: -21.5, max: 21.5, rate: 0.5}
objective: {weights: {alpha: 0.001, beta: 0.001}}
end: {rotation_below: 1.0, max_steps: 200}
check_path: {hold: 5.0, tolerance: 1.0}
plot:
  states: [alpha, beta, p, q, r]
  title: "Figure 3: recovery from autorotational roll (eq. 5.3), fifth-order model"
