# A->B reaction in a CSTR (Uppal, Ray & Poore 1974; AUTO demo 'ab'):
# continuation in the Damkohler number p1 with p2 = 14, p3 = 2 (set here: the model's default
# is the demo's p3 = 3, which has two Hopf points and no folds).
# Expected: an S-shaped branch with two folds (LP) and Hopf points (H).
kind: continuation
name: ab_reaction
description: A->B reaction, equilibria versus the Damkohler number p1 (p2 = 14, p3 = 2).
model: ab_reaction
parameters:
  p2: 14
  p3: 2
continuation:
  parameter: p1
  range: [0.0, 0.25]
  start_value: 0.0
  direction: up
  ds: 0.01
  ds_max: 0.05
  max_points: 2000
detect: {fold: true, branch: true, hopf: true}
branch_switching: {enabled: false}
start:
  state: {u1: 0.0, u2: 0.0}
plot:
  states: [u1, u2]
  title: "A->B reaction: equilibria vs p1 (p2 = 14, p3 = 2)"
