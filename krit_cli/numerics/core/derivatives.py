"""Derivatives of model right-hand sides, inside numba.

Central differences with step ``h_i = FD_STEP * max(1, |x_i|)``, ``FD_STEP = eps**(1/3)``
(about 6.1e-6): truncation and rounding errors balance at about 1e-10 relative for
smooth right-hand sides (Nocedal & Wright, *Numerical Optimization*, 2nd ed., sec. 8.1).
"""

import numpy as np
from numba import njit

from .signatures import F64_1D, F64_2D, JAC_SIG, RHS_TYPE, JAC_TYPE
from numba import types

FD_STEP = np.finfo(np.float64).eps ** (1.0 / 3.0)


@njit(JAC_SIG, cache=True)
def missing_jacobian(x, p, J):
    """Placeholder passed as ``jac`` when a model has no analytic Jacobian."""
    J[:, :] = np.nan


@njit(cache=True)
def fd_jacobian(rhs, x, p, J):
    """df/dx by central differences into ``J`` (n x n)."""
    n = x.shape[0]
    xp = x.copy()
    fp = np.empty(n)
    fm = np.empty(n)
    for j in range(n):
        h = FD_STEP * max(1.0, abs(x[j]))
        xp[j] = x[j] + h
        rhs(xp, p, fp)
        xp[j] = x[j] - h
        rhs(xp, p, fm)
        xp[j] = x[j]
        for i in range(n):
            J[i, j] = (fp[i] - fm[i]) / (2.0 * h)


@njit(cache=True)
def fd_jacobian_forward(rhs, x, p, f0, J, xp, fp):
    """df/dx by forward differences from f0 = f(x) (n calls, step sqrt(eps) max(1, |x_j|);
    error ~1e-8 relative: enough for Rosenbrock stages, as in Hairer & Wanner's RODAS).
    ``xp``, ``fp``: work vectors of length n."""
    n = x.shape[0]
    h0 = np.sqrt(np.finfo(np.float64).eps)
    for j in range(n):
        xp[j] = x[j]
    for j in range(n):
        h = h0 * max(1.0, abs(x[j]))
        xp[j] = x[j] + h
        h = xp[j] - x[j]  # the step actually taken in floating point
        rhs(xp, p, fp)
        xp[j] = x[j]
        for i in range(n):
            J[i, j] = (fp[i] - f0[i]) / h


@njit(cache=True)
def jacobian(rhs, jac, has_jac, x, p, J):
    """df/dx: the model's analytic Jacobian when ``has_jac``, else central differences."""
    if has_jac:
        jac(x, p, J)
    else:
        fd_jacobian(rhs, x, p, J)


@njit(cache=True)
def param_derivative(rhs, x, p, k, out):
    """df/dp_k by central differences into ``out``."""
    n = x.shape[0]
    pp = p.copy()
    fm = np.empty(n)
    h = FD_STEP * max(1.0, abs(p[k]))
    pp[k] = p[k] + h
    rhs(x, pp, out)
    pp[k] = p[k] - h
    rhs(x, pp, fm)
    for i in range(n):
        out[i] = (out[i] - fm[i]) / (2.0 * h)


@njit(types.void(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, F64_2D), cache=True)
def jacobian_entry(rhs, jac, has_jac, x, p, J):
    """Python-callable :func:`jacobian` (explicit signature, cached)."""
    jacobian(rhs, jac, has_jac, x, p, J)


@njit(cache=True)
def directional_step(H, x, u):
    """Finite-difference step ``h`` along ``u / |u|`` with ``h |u_i| / |u| <= H max(1, |x_i|)`` for all i.

    Scaling the step per component keeps directional derivatives accurate on badly
    scaled states (an angle in rad beside a thrust of 4e4 N): a step taken relative to
    ``max |x_i|`` would move the small components by O(100).
    """
    nu = 0.0
    for i in range(u.shape[0]):
        nu += u[i] * u[i]
    nu = np.sqrt(nu)
    s = np.inf
    for i in range(x.shape[0]):
        a = abs(u[i])
        if a > 0.0:
            s = min(s, max(1.0, abs(x[i])) * nu / a)
    if not np.isfinite(s):
        s = 1.0
    return H * s
