# Figure 4a: pitch-balance (solid) and roll/yaw-balance (dashed) curves of the built-in fighter's steady
# spins in the plane (p_w b/2V, alpha) at phi_s = -25 deg with the yaw asymmetry on, through the left and
# the right flat spin. cm0 enters only the pitching moment: continuing a spin in it keeps every other
# equation balanced (the roll/yaw curve); cn_as enters only the yawing moment (the pitch curve). Where a
# curve crosses the nominal coefficient the spin equations hold: black = stable or oscillatory unstable,
# white = aperiodically unstable.
kind: spin_balance
name: fig04a_spin_balance
description: Built-in fighter, balance curves and steady spins (figure 4a), left and right.
model: fighter_open
parameters: {altitude: 3000.0, asym_at_beta0: 1.0, phi_s: -25.0, eta: 0.0, da: 0.0, dr: 0.0}
seeds:
  - state: {alpha: 68.93, beta: -2.458, p: -16.71, q: 7.891, r: -46.93, V: 62.73, theta: -19.35, phi: -9.543}
  - state: {alpha: 70.0, beta: 0.9, p: 17.0, q: 3.0, r: 50.0, V: 62.0, theta: -19.0, phi: 6.9}
balance: {pitch_parameter: cm0, yaw_parameter: cn_as, pitch_span: 0.3, yaw_span: 0.5, ds_max: 0.02, max_points: 1500}
plot:
  alpha_range: [40.0, 90.0]
  title: "Figure 4a: pitch (solid) and roll/yaw (dashed) balance, phi_s = -25 deg"
