# A->B reaction at p3 = 3 near its generalised Hopf (Bautin) point: the Hopf curve of the
# equilibria and the fold-of-cycles (LPC) curve of the closed orbits in the plane (p1, p2). The
# orbit family born at the Hopf point of the line p1 at p2 = 11.5 turns at a fold of cycles (LPC1);
# its LPC curve ends where the cycle amplitude goes to zero, at the GH point of the Hopf curve
# (both located independently: tests/test_boundary_study.py compares them).
kind: boundary
name: ab_bautin_boundary
description: A->B reaction, Hopf and fold-of-cycles curves around the Bautin point (p3 = 3).
model: ab_reaction
parameters: {p2: 11.5, p3: 3}
plane:
  x: {parameter: p1, range: [0.2, 0.4]}
  y: {parameter: p2, range: [10.0, 14.0]}
curves:
  - id: hopf
    type: hopf
    start:
      line: {parameter: p1, at: 11.5, range: [0.0, 0.4], state: {u1: 0, u2: 0}}
      pick: H1
  - id: lpc
    type: lpc
    start:
      line: {parameter: p1, at: 11.5, range: [0.0, 0.4], state: {u1: 0, u2: 0}}
      family: {from_hopf: H1, ntst: 40, ncol: 4}
      pick: LPC1
    ds: 0.01
    ds_max: 0.05
    max_points: 300
plot:
  title: "A->B reaction (p3 = 3): Hopf and fold-of-cycles curves at the Bautin point"
