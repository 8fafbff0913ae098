# Figure 1 of Goman & Khramtsovsky (1998), second panel: the paper's "the dependence of roll- and
# yaw-moment coefficients on sideslip in the region with C_l_beta > 0 is nonlinear". C_l and C_n
# of the built-in fighter against sideslip at alpha = 65 deg (inside the region C_l_beta(alpha, 0) > 0,
# alpha > 57.1 deg, of studies/fig01_derivatives.yaml), p_w = 0: for |beta| <= 4 deg C_l_beta = +0.01
# and C_n_beta = +0.2 per rad (the steady spins sit there, |beta| <= 2.5 deg); from 4 to 14 deg they
# change by -0.2 and -0.3 (clb_swn, cnb_swn, bet_sw0, bet_sw of fighter_aero.yaml): C_l(beta) turns
# stable and C_n(beta) turns over (C_n(20 deg) = -0.035). The same on the whole spin plateau
# (63.5..90 deg); another alpha: --set point.alpha=75.
kind: sweep
name: fig01_sideslip
description: Built-in fighter, C_l and C_n vs sideslip at alpha = 65 deg (C_l_beta > 0 region), p_w = 0 (paper figure 1).
model: fighter_open
parameters:
  phi_s: -25.0
  eta: 0.0
  da: 0.0
  dr: 0.0
  asym_at_beta0: 0.0
sweep:
  variable: beta
  range: [-30.0, 30.0]
  points: 241
point: {alpha: 65.0, pw_hat: 0.0, q_hat: 0.0, rw_hat: 0.0}
outputs: [C_l, C_n]
derivatives:
  - {of: [C_l, C_n], wrt: beta}
plot:
  groups:
    - [C_l, C_n]
    - [C_l_beta, C_n_beta]
  title: "Fighter: C_l, C_n vs sideslip at alpha = 65 deg (C_l_beta > 0), figure 1"
