"""Local stability class of an equilibrium from the eigenvalues of its Jacobian.

Codes are those of :class:`krit_cli.numerics.core.results.Stability`:
STABLE (0) no eigenvalue with Re > tol; APERIODIC (1) a real eigenvalue with Re > tol;
OSCILLATORY (2) a complex pair with Re > tol; MIXED (3) both.

Tolerance: an eigenvalue counts as unstable when ``Re(lambda) > tol`` and as complex when
``|Im(lambda)| > tol``. :func:`default_stability_tol` gives
``tol = STABILITY_REL_TOL * max(1, max|lambda|)`` with ``STABILITY_REL_TOL = 1e-8``: well
above the rounding error of a LAPACK eigenvalue (~eps * ||J||) and far below any
physically meaningful growth rate. Eigenvalues with ``|Re| <= tol`` are neutral and do
not make a point unstable (a point exactly at a bifurcation is reported STABLE if no other
eigenvalue is unstable).
"""

import numpy as np
from numba import njit, types

from .signatures import C128_1D

STABILITY_REL_TOL = 1e-8

STABLE = 0
APERIODIC = 1
OSCILLATORY = 2
MIXED = 3


@njit(types.int64(C128_1D, types.float64), cache=True)
def stability_class(eigs, tol):
    """Stability code (0..3, see module doc) of eigenvalues ``eigs`` with threshold ``tol``."""
    real_unstable = False
    complex_unstable = False
    for k in range(eigs.shape[0]):
        e = eigs[k]
        if e.real > tol:
            if abs(e.imag) > tol:
                complex_unstable = True
            else:
                real_unstable = True
    if real_unstable and complex_unstable:
        return MIXED
    if real_unstable:
        return APERIODIC
    if complex_unstable:
        return OSCILLATORY
    return STABLE


@njit(types.float64(C128_1D), cache=True)
def default_stability_tol(eigs):
    """``STABILITY_REL_TOL * max(1, max |lambda|)``."""
    scale = 1.0
    for k in range(eigs.shape[0]):
        a = abs(eigs[k])
        if a > scale:
            scale = a
    return STABILITY_REL_TOL * scale


def classify(eigs) -> int:
    """Python convenience: stability code of ``eigs`` with the default tolerance."""
    e = np.ascontiguousarray(eigs, dtype=np.complex128)
    return int(stability_class(e, default_stability_tol(e)))
