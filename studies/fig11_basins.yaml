# Paper figure 11 (Goman & Khramtsovsky 1998): domains of attraction of the closed-loop fighter
# at stabilator -24 deg, aileron = rudder = 0, K_omega = 9, K_beta = 1.0 (differential stabilator
# eta = K_beta beta - K_omega r_w b/2V, |eta| <= 5 deg), cross-section in (p, beta) through the
# symmetric equilibrium. The attractors are discovered (no guesses): Newton from the reference
# equilibrium, recurrence on a Poincare section from the end states of the grid nodes.
# Expected (../shared/PAPER-TARGETS.md, figures 10-13): the medium orbit and the large orbit; the equilibrium is oscillatory unstable.
kind: basin
name: fig11_basins
description: Closed-loop fighter, phi_s = -24 deg, K_beta = 1.0, K_omega = 9 (paper figure 11).
model: fighter
parameters:
  phi_s_cmd: -24.0
  da_cmd: 0.0
  dr_cmd: 0.0
  K_beta: 1.0
  K_omega: 9.0
  asym_at_beta0: 0.0
section:
  axes: [p, beta]
  ranges: {p: [-60.0, 60.0], beta: [-20.0, 20.5]}  # 20.5: no node exactly on the unstable equilibrium (beta = 0), which would stay there (unresolved)
  resolution: [33, 33]  # coarse grid; 3 levels of refinement: the 257 x 257 lattice of a 256 x 256 grid
  refine: {levels: 3, min_nodes: 8}
  reference_equilibrium: {alpha: 30.0, theta: 10.0, phi_s: -24.0}
attractors: auto
discovery:
  samples: [10, 10]
  t_transient: 200.0
  t_window: 100.0
integration:
  method: dopri5
  rtol: 1.0e-7
  atol: 1.0e-9
  t_max: 600.0
  bound: 1.0e6  # |state| limit in internal units: thrust T is about 4e4 N
plot:
  title: "Figure 11: closed loop, phi_s = -24 deg, K_beta = 1.0, K_omega = 9: domains of attraction in (p, beta)"
  style: image  # filled lattice for the fine map; style: markers for the paper's symbols
