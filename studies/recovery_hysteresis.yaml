# x' = delta + x - x^3 with W = (x + 3/2)^2 from x = 3/2: the descent (eq. 5.3) follows the upper sheet
# to the fold at x = 1/sqrt(3), jumps to the lower sheet (x = -2/sqrt(3) at the fold), ends at x = -3/2, delta = -15/8.
kind: recovery
name: hysteresis_recovery
model: hysteresis
parameters: {delta: 1.875}
start: {state: {x: 1.5}}
controls:
  delta: {min: -5, max: 5, rate: 0.05}
objective: {expression: "(x + 3/2)**2"}
end: {gradient_tol: 1.0e-14, max_steps: 500}
check_path: {hold: 20.0, tolerance: 1.0e-2}
