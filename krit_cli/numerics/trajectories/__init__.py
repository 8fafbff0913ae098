"""Trajectories: Dormand-Prince 5(4) with dense output and RODAS4 for stiff models, events
(planes, regions) located on the dense output, stop sets, and ensembles over numba threads.

Files (one per method, as scipy's ``integrate/_ivp``): :mod:`.common` (status codes, layouts, error
norm, starting step), :mod:`.dopri5`, :mod:`.rodas4`, :mod:`.events`, :mod:`.kernel` (``solve_core`` over
the records TrajStart, TrajOptions, Stops, TrajOut, and the entry points), :mod:`.integrate` (the
Python API).

The kernels:

* ``dopri5``: explicit Dormand-Prince 5(4), FSAL, with the 4th-order continuous
  extension (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., sec. II.4-II.6,
  the coefficients of their code DOPRI5), step control with safety 0.9 and the
  PI (Lund-stabilised) controller of DOPRI5 (beta = 0.04).
* ``rodas4``: the L-stable, stiffly accurate Rosenbrock method RODAS4 of order 4 with an
  embedded order-3 estimate (Hairer & Wanner, *Solving ODEs II*, 2nd ed., sec. IV.7,
  the coefficients of Hairer's code RODAS, in the transformed variables u_i);
  autonomous form (the models are f(x, p)); dense output by cubic Hermite interpolation
  (order 3) from (x0, f0, x1, f1), f1 being the next step's first stage anyway.

Everything a trajectory can do is in :func:`solve_core`: output at requested times,
secant-plane crossings (located on the dense output by the Illinois method), a
user region function g(x, p) < 0, attractor neighbourhoods (ellipsoids checked at step
ends, secant-plane discs checked at located crossings), divergence and limits.
"""

from .._lazy import lazy_exports

_EXPORTS = {
    "integrate": ".integrate",
    "integrate_ensemble": ".integrate",
    "Trajectory": ".integrate",
    "EnsembleResult": ".integrate",
    "PlaneEvent": ".integrate",
    "RegionEvent": ".integrate",
    "EllipsoidStop": ".integrate",
    "SecantStop": ".integrate",
    "StopSet": ".integrate",
    "status_message": ".integrate",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
