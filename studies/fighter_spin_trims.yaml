# Steady spins of the built-in fighter as trims (issue: "or a steady spin's alpha and coning rate"):
# the angle of attack and the rotation rate about the vertical are demanded, the flight path is
# free (gamma: null), and the speed, sideslip, attitude, mean stabilator and aileron that hold the
# spin are solved for (rudder and differential stabilator at 0, thrust 40 kN, yaw asymmetry on).
# At alpha = 68.93 deg and -50.44 deg/s this is the stable left flat spin that the model has at
# phi_s = -25 deg with neutral aileron (docs/aircraft.md, flat spins): the trim returns those controls.
kind: trim
name: fighter_spin_trims
description: Built-in fighter, steady left spins at -50.44 deg/s, controls that hold them against alpha.
model: fighter_open
parameters: {altitude: 3000.0, asym_at_beta0: 1.0}
demand:
  alpha: [66.0, 67.0, 68.0, 68.92843647582538, 70.0, 71.0]
  turn_rate: -50.44194059074443
  gamma: null
trim:
  free: [V, beta, theta, phi, phi_s, da]
  fixed: {eta: 0.0, dr: 0.0}
  guess: {V: 62.7, beta: -2.5, theta: -19.3, phi: -9.5, phi_s: -25.0, da: 0.0}
  bounds: {phi_s: [-35.0, 25.0], da: [-21.5, 21.5]}
plot:
  quantities: [phi_s, da, V, beta, theta]
  title: "Fighter: steady left spins at -50.4 deg/s, the controls that hold them"
