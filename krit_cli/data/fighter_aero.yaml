# Aerodynamic data of krit's hypothetical high-incidence fighter.
#
# Structure: Goman & Khramtsovsky (1998), eq. (2.5) (+ one unsteady term of eq. (2.4), see C_l_betadot).  Every aerodynamic function is a smooth
# analytic form (polynomials in alpha, Gaussian bumps bump(a; c, w) = exp(-((a - c)/w)^2),
# rational steps N(x; rho) = x^2/(x^2 + rho^2), x^4/(x^4 + rho^4)); the forms are written next to each group
# and in docs/aircraft.md.  The coefficients below are model parameters (group "aero") appended
# to the parameter vector, so krit can continue in them.
#
# Units: `unit: rad` entries are ANGLES and are written here in DEGREES (converted on load);
# derivatives are per radian of the angle they multiply; rates are non-dimensional
# (p_w b/2V, r_w b/2V, q cbar/2V).  alpha, phi_s, eta, da, dr in radians inside the formulas.
#
# The values were tuned with krit itself (krit_cli/tuning/fighter.py; the why of each step: docs/aircraft.md).
coefficients:
  # ---- C_X(alpha, phi_s) = cx0 + cx_a a + cx_a2 a^2 + cx_ph2 phi_s^2
  cx0:    {value: -0.03,  description: "axial force at alpha = 0"}
  cx_a:   {value: 0.35,   description: "C_X slope in alpha"}
  cx_a2:  {value: -0.45,  description: "C_X curvature in alpha"}
  cx_ph2: {value: -0.30,  description: "stabilator drag, C_X per phi_s^2"}
  # ---- C_Z(alpha, phi_s) = -(cz_sc sin a cos a + cz_ss sin^2 a) + cz_ph phi_s
  cz_sc:  {value: 2.0,    description: "normal force, sin(a) cos(a) term"}
  cz_ss:  {value: 1.9,    description: "normal force, sin(a)^2 (cross-flow) term"}
  cz_ph:  {value: -0.44,  description: "C_Z per rad of mean stabilator"}
  # ---- C_m(alpha, phi_s) + C_mq(alpha) q cbar/2V,  C_m = cm0 + cm_a a + cm_a2 a^2 + cm_ph phi_s + cm_sp B_as(a)
  cm0:    {value: 0.06,   description: "pitching moment at alpha = 0, phi_s = 0"}
  cm_a:   {value: -0.55,  description: "pitch stiffness"}
  cm_a2:  {value: 0.0,    description: "pitch stiffness curvature"}
  cm_ph:  {value: -0.60,  description: "pitch control power of the mean stabilator"}
  cmq0:   {value: -6.0,   description: "pitch damping C_mq = cmq0 + cmq_a a"}
  cmq_a:  {value: 0.0,    description: "pitch damping slope in alpha"}
  # ---- C_Y = cy_b beta + cy_rw r_w b/2V + cy_da da + cy_dr dr
  cy_b:   {value: -0.6,   description: "side force due to sideslip"}
  cy_rw:  {value: 0.4,    description: "side force due to wind-body yaw rate"}
  cy_da:  {value: 0.0,    description: "side force per rad aileron"}
  cy_dr:  {value: 0.15,   description: "side force per rad rudder"}
  # ---- C_l_beta(alpha, beta) = clb0 + clb_a a + B(a) [clb_hi + s clb_b1 beta + clb_b2 beta^2]
  #      B(a) = bump(a; clb_c, clb_w), s = switch beta_asymmetry (1: the data, 0: symmetric in beta)
  clb0:   {value: -0.19868,  description: "dihedral effect, constant part"}
  clb_a:  {value: 0.2,    description: "dihedral effect, slope in alpha"}
  clb_hi: {value: 0,   description: "high-alpha bump of C_l_beta (makes it positive)"}
  clb_c:  {value: 35.0,   unit: rad, description: "centre of the C_l_beta bump"}
  clb_w:  {value: 4.0,    unit: rad, description: "half-width of the C_l_beta bump"}
  clb_b1: {value: 0.05,    description: "C_l_beta term linear in beta (asymmetric in beta)"}
  clb_b2: {value: -1.0,   description: "C_l_beta term quadratic in beta"}
  # ---- C_n_beta(alpha, beta) = cnb0 + cnb_a a + B_n(a) [cnb_hi + s cnb_b1 beta + cnb_b2 beta^2]  (B_n = bump(a; cnb_c, cnb_w))
  cnb0:   {value: 0.15,   description: "weathercock stability, constant part"}
  cnb_a:  {value: -0.1,  description: "weathercock stability, slope in alpha"}
  cnb_hi: {value: 0.0,    description: "high-alpha bump of C_n_beta"}
  cnb_c:  {value: 35.0,   unit: rad, description: "centre of the C_n_beta bump"}
  cnb_w:  {value: 5.0,    unit: rad, description: "half-width of the C_n_beta bump"}
  cnb_b1: {value: 0.0,    description: "C_n_beta term linear in beta (asymmetric in beta)"}
  cnb_b2: {value: 0.0,    description: "C_n_beta term quadratic in beta"}
  #      + (cnbn1 + cnbn1_a T(a)) M_1(beta) + sum_k=2..4 (cnbn_k + cnbn_k_a T(a)) M_k(beta),
  #      M_1 = beta^2/(beta^2 + bet1^2), M_k = beta^4/(beta^4 + bet_k^4), T(a) = tanh((a - alpha_ref)/alpha_w)
  #      (optional sideslip-amplitude terms; zero in the tuned data)
  cnbn1:  {value: 0.0,  description: "C_n_beta change for |beta| >> bet1"}
  cnbn1_a: {value: 0.0, description: "alpha-step part of cnbn1"}
  bet1:   {value: 0.6, unit: rad, description: "sideslip scale of the nonlinearity 1"}
  cnbn2:  {value: 0.0,  description: "C_n_beta change for |beta| >> bet2"}
  cnbn2_a: {value: 0.0, description: "alpha-step part of cnbn2"}
  bet2:   {value: 2.3, unit: rad, description: "sideslip scale of the nonlinearity 2"}
  cnbn3:  {value: 0.0,  description: "C_n_beta change for |beta| >> bet3"}
  cnbn3_a: {value: 0.0, description: "alpha-step part of cnbn3"}
  bet3:   {value: 5.2, unit: rad, description: "sideslip scale of the nonlinearity 3"}
  cnbn4:  {value: 0.0,  description: "C_n_beta change for |beta| >> bet4"}
  cnbn4_a: {value: 0.0, description: "alpha-step part of cnbn4"}
  bet4:   {value: 10.3, unit: rad, description: "sideslip scale of the nonlinearity 4"}
  # ---- rotary derivatives (coning rate p_w b/2V), B_p(a) = bump(a; clp_c, clp_w):
  #      C_l_pw(a, phi_s) = clp0 + B_p(a) [clp_hi + clp_ph (phi_s - phi_ref)]
  #      C_n_pw(a, phi_s) = cnp0 + B_p(a) [cnp_hi + cnp_ph (phi_s - phi_ref)]
  #      (+ clp_sp B_as(a), cnp_sp B_as(a); the flat-spin blend W_s and the moderate-alpha stabilator
  #      term W_m (phi_s - phi_m), see the end of the file)
  clp0:   {value: -0.30,  description: "roll damping in coning, low alpha"}
  clp_hi: {value: 0.3,   description: "high-alpha propelling bump of C_l_pw"}
  clp_ph: {value: 0.0,    description: "dependence of the C_l_pw bump on mean stabilator"}
  clp_c:  {value: 34.0267,   unit: rad, description: "centre of the rotary bump"}
  clp_w:  {value: 10,    unit: rad, description: "half-width of the rotary bump"}
  cnp0:   {value: -0.02,  description: "C_n_pw, low alpha"}
  cnp_hi: {value: 0.0,    description: "high-alpha bump of C_n_pw"}
  cnp_ph: {value: 0.0,    description: "dependence of the C_n_pw bump on mean stabilator"}
  phi_ref: {value: -25.0, unit: rad, description: "reference mean stabilator of the rotary data"}
  # ---- wind-body yaw-rate derivatives (the paper's C_l_rw(a, |r_w|), C_n_rw(a, |r_w|); here linear in r_w):
  #      C_l_rw(a) = clr0 + clr_a a + clr_hi B_p(a),   C_n_rw(a) = cnr0 + cnr_a a + cnr_hi B_p(a)
  clr0:   {value: 0.1874,   description: "C_l_rw, constant part"}
  clr_a:  {value: 0.0,    description: "C_l_rw, slope in alpha"}
  clr_hi: {value: -0.25446, description: "C_l_rw high-alpha bump (shape B_p)"}
  cnr0:   {value: -0.30,  description: "yaw damping, constant part"}
  cnr_a:  {value: 0.0,    description: "yaw damping, slope in alpha"}
  cnr_hi: {value: 0.39097, description: "C_n_rw high-alpha bump (shape B_p)"}
  # ---- unsteady sideslip derivative of eq. (2.4), amplitude dependent (x = beta' b/2V):
  #      C_l += C_l_betadot(a, |x|) x,  C_l_betadot = (cld1 + cld1_a T) N_1(x) + sum_k=2..4 (cld_k + cld_k_a T) N_k(x),
  #      N_1 = x^2/(x^2 + rho1^2), N_k = x^4/(x^4 + rho_k^4), T(a) = tanh((a - alpha_ref)/alpha_w).
  #      Zero at every equilibrium; sets the criticality of the Hopf points and the orbit amplitudes.
  cld1:   {value: 0,   description: "C_l_betadot for |x| >> rho1"}
  cld1_a: {value: -0.035,   description: "alpha-step part of cld1"}
  rho1:   {value: 0.0015, description: "scale 1 of |beta' b/2V|"}
  cld2:   {value: -0.11,   description: "C_l_betadot step at rho2"}
  cld2_a: {value: 0.11,   description: "alpha-step part of cld2"}
  rho2:   {value: 0.004, description: "scale 2 of |beta' b/2V|"}
  cld3:   {value: 0.104,   description: "C_l_betadot step at rho3"}
  cld3_a: {value: -0.213,   description: "alpha-step part of cld3"}
  rho3:   {value: 0.011, description: "scale 3 of |beta' b/2V|"}
  cld4:   {value: -0.42,   description: "C_l_betadot step at rho4"}
  cld4_a: {value: 0.0,   description: "alpha-step part of cld4"}
  rho4:   {value: 0.022, description: "scale 4 of |beta' b/2V|"}
  alpha_ref: {value: 33.5, unit: rad, description: "centre of the alpha step T(a) of the nonlinear terms"}
  alpha_w: {value: 2.0, unit: rad, description: "width of the alpha step T(a) = tanh((a - alpha_ref)/alpha_w)"}
  # ---- asymmetry at beta = 0 (switch asym_at_beta0):  C_l_as = cl_as B_as(a), C_n_as = cn_as B_as(a)
  cl_as:  {value: 0.0,    description: "roll asymmetry amplitude"}
  cn_as:  {value: 0.004,  description: "yaw asymmetry amplitude"}
  as_c:   {value: 65.0,   unit: rad, description: "centre of the asymmetry bump"}
  as_w:   {value: 10.0,   unit: rad, description: "half-width of the asymmetry bump"}
  # ---- differential stabilator: C_l_eta(a, phi_s) = cle0 + cle_a a + cle_ph phi_s, same for C_n_eta
  cle0:   {value: 0.01,  description: "roll power of differential stabilator"}
  cle_a:  {value: 0.0,    description: "alpha slope of C_l_eta"}
  cle_ph: {value: 0.0,    description: "phi_s slope of C_l_eta"}
  cne0:   {value: 0.1035,   description: "yaw power of differential stabilator"}
  cne_a:  {value: 0.0,    description: "alpha slope of C_n_eta"}
  cne_ph: {value: 0.0,    description: "phi_s slope of C_n_eta"}
  # ---- aileron and rudder: C_(l,n)_da(a,|da|) = (c0 + c_a a)(1 - k_da da^2), same for rudder
  clda0:  {value: -0.06,  description: "aileron roll power"}
  clda_a: {value: 0.08,   description: "alpha slope of aileron roll power"}
  cnda0:  {value: 0.005,  description: "aileron yaw"}
  cnda_a: {value: -0.01,  description: "alpha slope of aileron yaw"}
  k_da:   {value: 0.5,    description: "loss of aileron power with |da|, per rad^2"}
  cldr0:  {value: 0.01,   description: "rudder roll"}
  cldr_a: {value: 0.0,    description: "alpha slope of rudder roll"}
  cndr0:  {value: -0.07,  description: "rudder yaw power"}
  cndr_a: {value: 0.09,   description: "alpha slope of rudder yaw power"}
  k_dr:   {value: 0.5,    description: "loss of rudder power with |dr|, per rad^2"}
  # ---- spin region (flat spin): C_l_pw += clp_sp B_as(a), C_n_pw += cnp_sp B_as(a), C_m += cm_sp B_as(a),
  #      B_as = bump(a; as_c, as_w) (not switched off with the asymmetry)
  clp_sp: {value: 0.28,    description: "C_l_pw change in the spin region"}
  cnp_sp: {value: -0.2,    description: "C_n_pw change in the spin region"}
  cm_sp:  {value: 0.3,    description: "C_m change (pitch-up) in the spin region"}
  # ---- flat-spin region (rotary-balance data of the spin; docs/aircraft.md, rows 12-17).
  #      W_s(a) = S((a - sw_lo)/sw_r) S((sw_hi - a)/sw_r), S the C-infinity step (S(t) = 0 for t <= 0,
  #      1 for t >= 1, e(t)/(e(t) + e(1 - t)) between, e(t) = exp(-1/t)): EXACTLY 0 for a <= sw_lo
  #      (the wing-rock range and the C_l_beta zero at 57.1 deg are untouched) and exactly 1 on [sw_lo + sw_r, sw_hi - sw_r].
  #      C_l_pw = (1 - W_s) [C_l_pw above] + W_s clp_sw         (propelling roll balances the inertial roll moment)
  #      C_n_pw = (1 - W_s) [C_n_pw above] + W_s (cnp_sw + cnp_sw3 (p_w b/2V)^2)   (yaw nonlinear in coning rate)
  #      C_l_beta = (1 - W_s) [C_l_beta above] + W_s clb_sw,  C_n_beta = (1 - W_s) [C_n_beta above] + W_s cnb_sw
  sw_lo:  {value: 57.5,   unit: rad, description: "lower end of the spin region (W_s = 0 below)"}
  sw_hi:  {value: 120.0,  unit: rad, description: "upper end of the spin region (W_s = 0 above)"}
  sw_r:   {value: 6.0,    unit: rad, description: "ramp width of the spin-region plateau W_s"}
  clp_sw: {value: 0.025,  description: "C_l_pw in the spin region"}
  cnp_sw: {value: 0.1,    description: "C_n_pw in the spin region at small coning rate"}
  cnp_sw3: {value: -20.0, description: "C_n_pw per (p_w b/2V)^2 in the spin region"}
  clb_sw: {value: 0.01,   description: "C_l_beta in the spin region (blended: (1 - W_s) C_l_beta + W_s clb_sw)"}
  cnb_sw: {value: 0.2,    description: "C_n_beta in the spin region (blended: (1 - W_s) C_n_beta + W_s cnb_sw)"}
  #      nonlinear in sideslip there (figure 1: "in the region with C_l_beta > 0 the dependence of C_l and C_n on
  #      sideslip is nonlinear"): clb_sw -> clb_sw + clb_swn M(beta), cnb_sw -> cnb_sw + cnb_swn M(beta),
  #      M(beta) = S((|beta| - bet_sw0)/bet_sw) (S the C-infinity step above): EXACTLY 0 for |beta| <= bet_sw0,
  #      so the steady spins (|beta| <= 2.5 deg) do not move; 1 for |beta| >= bet_sw0 + bet_sw: at large
  #      sideslip the dihedral turns stable and the weathercock stability is lost
  clb_swn: {value: -0.2,  description: "C_l_beta change in the spin region for |beta| >= bet_sw0 + bet_sw"}
  cnb_swn: {value: -0.3,  description: "C_n_beta change in the spin region for |beta| >= bet_sw0 + bet_sw"}
  bet_sw0: {value: 4.0,   unit: rad, description: "sideslip below which the spin-region C_l_beta, C_n_beta are constant"}
  bet_sw: {value: 10.0,   unit: rad, description: "sideslip ramp width of the spin-region nonlinearity"}
  # ---- stabilator dependence of the rotary derivatives at moderate alpha (roll coupling, figure 3):
  #      W_m(a) = exp(1 - 1/(1 - d^2)), d = (2a - mw_lo - mw_hi)/(mw_hi - mw_lo), for |d| < 1, EXACTLY 0
  #      outside (mw_lo, mw_hi) (so the wing-rock range, alpha > 20 deg, is untouched):
  #      C_l_pw += clp_m W_m(a) (phi_s - phi_m),  C_n_pw += cnp_m W_m(a) (phi_s - phi_m)
  #      (the horizontal-tail deflection changes the flow at the vertical tail, whose share of the
  #      moments due to roll rate dominates at moderate alpha; the spin-region blend above does not apply here)
  mw_lo:  {value: -10.0,  unit: rad, description: "lower end of the moderate-alpha window"}
  mw_hi:  {value: 20.0,   unit: rad, description: "upper end of the moderate-alpha window"}
  clp_m:  {value: 1.0,    description: "d C_l_pw / d phi_s at the window centre"}
  cnp_m:  {value: 0.2,    description: "d C_n_pw / d phi_s at the window centre"}
  phi_m:  {value: -5.0,   unit: rad, description: "reference mean stabilator of the moderate-alpha term"}
  # ---- loss of roll damping at high roll rate, moderate alpha (roll-coupling autorotation, figure 3):
  #      C_l_pw += clp_r W_m(a) N4(p_w b/2V; rho_r(a)),  N4(x; rho) = x^4/(x^4 + rho^4),  rho_r(a) = rr0 exp(rr_a a)
  #      (the wing tip going down meets a local incidence a + (2y/b) p_w b/2V: at high roll rate it
  #      separates and the roll damping drops; the higher the trim alpha, the smaller the rate at which
  #      it happens, rr_a < 0). Exactly 0 outside the window W_m (-10..20 deg), like clp_m.
  clp_r:  {value: 0.8,    description: "change of C_l_pw at roll rates |p_w b/2V| >> rho_r (moderate alpha)"}
  rr0:    {value: 0.035,  description: "roll-rate scale rho_r of the damping loss at alpha = 0 (p_w b/2V)"}
  rr_a:   {value: -2.0,   description: "alpha dependence of rho_r: rho_r = rr0 exp(rr_a alpha), per rad"}
  rr_k:   {value: 2.0,    description: "upper end of the roll-rate band, as a multiple of rho_r"}
  # ---- pitch-up plateau just below the white spins (figure 4a: a lower black spin per direction):
  #      C_m += cm_b W_b(a), W_b(a) = S((a - mb_lo)/mb_r) S((mb_hi - a)/mb_r) (the plateau form of W_s):
  #      EXACTLY 0 outside (mb_lo, mb_hi), so the wing-rock range and the white and flat spins do not move
  cm_b:   {value: 0.1,    description: "pitching-moment change on the plateau W_b"}
  mb_lo:  {value: 54.5,   unit: rad, description: "lower end of the plateau W_b"}
  mb_hi:  {value: 60.6,   unit: rad, description: "upper end of the plateau W_b"}
  mb_r:   {value: 1.0,    unit: rad, description: "ramp width of the plateau W_b"}
  # ---- roll power of the differential stabilator at moderate trailing-edge-up mean stabilator (figure 9a):
  #      C_l_eta += cle_e W_e(phi_s), W_e = exp(1 - 1/(1 - d^2)), d = (2 phi_s - pe_lo - pe_hi)/(pe_hi - pe_lo)
  #      (the window form of W_m, in phi_s): EXACTLY 0 outside (pe_lo, pe_hi), so phi_s = -24 deg (figures
  #      9b-15) and -15 deg (the limit fold) do not move; with it K_beta stabilises the equilibrium at -20.9 deg
  #      (the roll due to K_beta beta opposes the wing-rock roll there)
  cle_e:  {value: 0.01,   description: "C_l_eta change at the centre of the mean-stabilator window W_e"}
  pe_lo:  {value: -23.5,  unit: rad, description: "lower end of the mean-stabilator window W_e"}
  pe_hi:  {value: -18.3,  unit: rad, description: "upper end of the mean-stabilator window W_e"}
