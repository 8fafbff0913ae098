# A control surface on its limit gives a "sharp" fold (Goman & Khramtsovsky 1998, sec. 2(b)):
# the closed-loop fighter (13 states) under rudder with sideslip feedback K_beta = 3, K_omega = 9.
# The sideslip feedback drives the differential stabilator eta to its +5 deg limit (LIM1, at the
# commanded value; the smoothed actuator then sits w ln 2 = 0.07 deg inside the limit); past it
# the equilibria fold twice (LP1, LP2) within 0.7 deg of rudder. branches.csv has the margin of
# every limit at every point and an at_limit column; special_points.csv names the surface.
kind: continuation
name: closed_loop_eta_limit
description: Closed-loop fighter vs rudder command, K_beta = 3, K_omega = 9; the differential stabilator reaches its limit and the branch folds.
model: fighter
parameters: {phi_s_cmd: -15.0, K_beta: 3.0, K_omega: 9.0, asym_at_beta0: 0.0}
continuation:
  parameter: dr_cmd
  range: [0.0, 29.5]
  direction: up
  ds: 0.01
  ds_max: 0.05
  max_points: 4000
branch_switching: {enabled: false}
start:
  state: {alpha: 24.0, beta: 0.0, p: 0.0, q: 0.0, r: 0.0, V: 80.0, theta: 10.0, phi: 0.0,
          phi_s: -15.0, eta: 0.0, da: 0.0, dr: 0.0, T: 40000.0}
plot:
  states: [beta, eta, phi, p]
  title: "Closed-loop fighter: rudder, eta reaches its limit (LIM) and the branch folds (LP)"
