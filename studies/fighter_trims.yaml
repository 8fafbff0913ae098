# Level-flight trims of the built-in fighter (open loop) at 3000 m, 60 to 250 m/s: for each speed,
# alpha, theta, the mean stabilator, thrust and the aileron and rudder that balance the yaw/roll
# asymmetry at high alpha (beta is solved too; the bank angle is held at 0, eta at 0).
# trims.csv: one row per speed with status, residual, stability and eigenvalues; trims.png.
# For a level turn give demand.turn_rate (deg/s): the bank angle then becomes an unknown.
kind: trim
name: fighter_trims
description: Built-in fighter (fighter_open), level trims at 3000 m against speed.
model: fighter_open
parameters: {altitude: 3000.0}
demand:
  speed: [60, 65, 70, 80, 90, 100, 120, 150, 200, 250]
  gamma: 0.0
trim:
  fixed: {eta: 0.0, phi: 0.0}
  guess: {alpha: 35.0, theta: 35.0, phi_s: -28.0, thrust: 55000.0}
  bounds: {phi_s: [-35.0, 25.0], thrust: [0.0, 120000.0], da: [-21.5, 21.5], dr: [-30.0, 30.0]}
plot:
  quantities: [alpha, phi_s, thrust, da]
  title: "Fighter: level trims at 3000 m"
