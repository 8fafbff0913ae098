# Figure 4b: recovery control from the flat spin (the black point at the higher alpha of figure 4a).
# Start: the left flat spin of the built-in fighter at phi_s = -25 deg as a spin trim (alpha and coning
# rate demanded, flight path free: the same trim as studies/fighter_spin_trims.yaml). W of eq. (5.1);
# the stabilator moves at up to 0.5 deg per step, aileron and rudder at 0.05 deg per step (their eq. 5.3
# gradient is larger but they destabilise the spin oscillatory: at equal rates the descent meets an
# oscillatory growth above 0.05 1/s within 5 steps and the jump ends on no stable equilibrium).
# The path follows the flat spin down in alpha to the fold where it merges with the white spin,
# jumps (controls frozen) to non-rotating flight, and descends further; it ends when W < 1e6 J.
kind: recovery
name: fig04b_spin_recovery
description: Built-in fighter, recovery from the left flat spin by eq. (5.3) with a dynamic jump (figure 4b).
model: fighter_open
parameters: {altitude: 3000.0, asym_at_beta0: 1.0, phi_s: -25.0}
start:
  trim:
    alpha: 68.92843647582538
    turn_rate: -50.44194059074443
    gamma: null
    free: [V, beta, theta, phi, phi_s, da]
    fixed: {eta: 0.0, dr: 0.0}
    guess: {V: 62.7, beta: -2.5, theta: -19.3, phi: -9.5, phi_s: -25.0, da: 0.0}
    bounds: {phi_s: [-35.0, 25.0], da: [-21.5, 21.5]}
controls:
  phi_s: {min: -35.0, max: 25.0, rate: 0.5}
  da: {min: -21.5, max: 21.5, rate: 0.05}
  dr: {min: -30.0, max: 30.0, rate: 0.05}
end: {w_below: 3.3e6, max_steps: 150}
descent: {oscillatory_growth: 0.05}
jump: {t_max: 900.0, t_chunk: 30.0}
check_path: {hold: 60.0, tolerance: 1.0, states: [alpha, beta, p, q, r]}
plot:
  states: [alpha, beta, p, q, r, V]
  title: "Figure 4b: recovery from the left flat spin (eq. 5.3), N = continuation step"
