# Figure 9(a) of Goman & Khramtsovsky (1998): bifurcation boundaries of the closed-loop fighter in
# the plane of the feedback gains (K_beta, K_omega), mean stabilator -20.9 deg (small wing rock, family one),
# aileron = rudder = 0, differential stabilator eta = K_beta beta - K_omega r_w b/2V limited to
# +-5 deg (eta_lim), with actuator rate saturation. The Hopf boundary (the equilibrium loses
# stability) starts from the Hopf point of the one-parameter continuation in K_omega at K_beta = 1,
# the fold-of-cycles boundary from the LPC point of the orbit family born there (NTST 40, NCOL 4).
# Variants as in fig09b_gain_plane.yaml (rate limits 30, 60, 120 deg/s; hard saturation for the
# Hopf boundary only). As in the paper's figure 9a, K_beta and K_omega stabilise the equilibrium: the
# Hopf curve runs from (K_beta, K_omega) = (1.68, 0) to (0, 1.76) and the fold-of-cycles curve, where the
# orbit vanishes, lies beyond it, from (2.53, 0.91) to (0, 3.51); region A beyond both
# (docs/aircraft.md, tuning row 21; tests/test_boundary_fighter.py).
# The four gain points of figures 10 to 13 (K_omega = 9; K_beta = 0.2, 1.0, 1.4, 1.8) are marked.
kind: boundary
name: fig09a_gain_plane
description: Closed-loop fighter, phi_s = -20.9 deg, Hopf and fold-of-cycles boundaries in the gain plane (K_beta, K_omega) (paper figure 9a).
model: fighter
parameters: {phi_s_cmd: -20.9, da_cmd: 0.0, dr_cmd: 0.0, eta_lim: 5.0, asym_at_beta0: 0.0}
plane:
  x: {parameter: K_beta, range: [0.0, 2.5]}
  y: {parameter: K_omega, range: [0.0, 15.0]}
curves:
  - id: hopf
    type: hopf
    start:
      line: {parameter: K_omega, at: 1.0, range: [0.0, 15.0], direction: up,
             state: {alpha: 30.0, V: 60.0, theta: 10.0, phi_s: -20.9, T: 40000.0}}
      pick: H1
    ds: 0.02
    ds_max: 0.1
  - id: lpc
    type: lpc
    start:
      line: {parameter: K_omega, at: 1.0, range: [0.0, 15.0], direction: up,
             state: {alpha: 30.0, V: 60.0, theta: 10.0, phi_s: -20.9, T: 40000.0}}
      family: {from_hopf: H1, ntst: 40, ncol: 4, period_max: 100}
      pick: LPC1
    ds: 0.02
    ds_max: 0.2
    max_points: 200
    variants: ["eta rate 60 deg/s", "eta rate 30 deg/s", "eta rate 120 deg/s"]  # as 9b
variants:
  - {name: "eta rate 60 deg/s", parameters: {eta_rate: 60.0}, style: "-"}
  - {name: "eta rate 30 deg/s", parameters: {eta_rate: 30.0}, style: "--"}
  - {name: "eta rate 120 deg/s", parameters: {eta_rate: 120.0}, style: "-."}
  - {name: "hard saturation, 60 deg/s", parameters: {eta_rate: 60.0, sat_width: 0.0}, style: ":"}
plot:
  title: "Fig. 9(a): closed-loop fighter, phi_s = -20.9 deg, gain plane"
  marks:
    - {name: "fig. 10", x: 0.2, y: 9.0}
    - {name: "fig. 11", x: 1.0, y: 9.0}
    - {name: "fig. 12", x: 1.4, y: 9.0}
    - {name: "fig. 13", x: 1.8, y: 9.0}
