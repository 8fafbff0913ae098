# A->B reaction (Uppal, Ray & Poore 1974; AUTO demo 'ab') at p3 = 3: fold and Hopf curves of the
# equilibria in the plane (p1, p2). Closed forms (tests/test_boundary_study.py): the fold curve has
# its cusp at (e^-2, 16); fold and Hopf curves meet at the Bogdanov-Takens point (e^(-4/3)/3, 64/3),
# where the Hopf curve ends (it turns into neutral saddles); the Hopf curve has a Bautin (GH) point.
# Both curves start from the one-parameter continuation in p1 at p2 = 20.
kind: boundary
name: ab_boundary
description: A->B reaction, fold and Hopf curves in (p1, p2) at p3 = 3.
model: ab_reaction
parameters: {p2: 20, p3: 3}
plane:
  x: {parameter: p1, range: [0.0, 0.3]}
  y: {parameter: p2, range: [5.0, 30.0]}
curves:
  - id: fold
    type: fold
    start:
      line: {parameter: p1, at: 20, range: [0.0, 0.25], state: {u1: 0, u2: 0}}
      pick: {type: fold, order: 1}
  - id: hopf
    type: hopf
    start:
      line: {parameter: p1, at: 20, range: [0.0, 0.25], state: {u1: 0, u2: 0}}
      pick: H1
plot:
  title: "A->B reaction (p3 = 3): fold and Hopf curves"
