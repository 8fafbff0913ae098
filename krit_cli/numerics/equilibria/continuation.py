"""Pseudo-arclength continuation of equilibria with detection and location of LP, BP, HB.

Curve H(u) = 0, u = (x, lambda) in R^(n+1), H(u) = F(x, p with p[k] = lambda).

* Predictor: u + ds t along the unit tangent (Keller 1977).
* Corrector: Moore-Penrose Newton (Allgower & Georg, *Introduction to Numerical
  Continuation Methods*, SIAM 2003, sec. 5.2; MATCONT's corrector): with
  M = [DH(u_i); v_i^T W], u_{i+1} = u_i - M^-1 [H(u_i); 0] and the tangent refreshed at each
  iterate, v_{i+1} = v_i - M^-1 [DH(u_i) v_i; 0], normalised. W = diag(1, .., 1, w^2) weighs the
  parameter (settings.param_weight = w) in the arclength norm.
* Step control: x growth after convergence in <= 3 iterations, halve on failure (no
  convergence, jump larger than ds from the prediction, or tangent turning by > 37 deg),
  STEP_TOO_SMALL below ds_min; ends at the parameter window (landing exactly on the end
  value by Newton at fixed parameter), at the state bound, at the point budget, or when
  the branch passes its start point again in the same direction (CLOSED).
* Test functions at every point (MATCONT style): LP = t_lambda (parameter component of the
  unit tangent); BP = det [DH; t^T W] (= det [A F_lambda; v^T]); an LP is reported only if the
  BP test keeps its sign; HB = sign(prod(l_i + l_j)) min|l_i + l_j| (bifurcation.hopf_test),
  neutral saddles rejected (reported as NS). A step across which more eigenvalues cross the
  imaginary axis than these sign changes account for (two Hopf pairs in one step leave the
  HB test's sign unchanged) is halved until they separate.
* Location of each sign change: Illinois regula falsi along the curve (points are
  corrected onto the curve orthogonally to the secant of the bracketing points), then Newton
  on the extended system (bifurcation.extended_newton) to ``locate_tol``.

The whole loop of one branch runs in one numba call (:func:`continue_entry`); each special
point is located by one call of :func:`locate_entry`.

This module re-exports the split files: :mod:`.common` (layouts, settings vector), :mod:`.steps` (the
named steps), :mod:`.kernel` (``continue_core``), :mod:`.locate` (``locate_core``), :mod:`.driver`
(``continue_equilibrium``, ``locate_special``), :mod:`.switching` (branch switching)."""

from .common import BranchOut, EqProblem, EqSettings, LocateOut, eq_settings  # noqa: F401
from .kernel import continue_core, continue_entry  # noqa: F401
from .locate import augmented_jacobian_entry, locate_core, locate_entry  # noqa: F401
from .driver import continue_equilibrium, locate_special  # noqa: F401
from .switching import branch_directions, continue_with_branch_switching  # noqa: F401
