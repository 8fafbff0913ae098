"""Damped Newton iteration for equilibria F(x, p) = 0 at fixed parameters.

Newton step A dx = -F with A = dF/dx (analytic or central differences, see
:mod:`derivatives`), then backtracking on ||F||_inf (halve the step up to 10 times while
the residual does not decrease; Dennis & Schnabel, *Numerical Methods for Unconstrained
Optimization and Nonlinear Equations*, sec. 6.3). Converged when ||F||_inf <= tol and
||dx||_inf <= tol * max(1, ||x||_inf) (or ||F||_inf <= tol * 1e-2).
"""

from typing import NamedTuple

import numpy as np
from numba import njit, types

from .derivatives import jacobian
from .linalg import inf_norm, lu_factor, lu_solve
from .signatures import F64_1D, JAC_TYPE, RHS_TYPE


class NewtonResult(NamedTuple):
    x: np.ndarray
    converged: bool
    residual: float
    iterations: int


@njit(cache=True)
def newton_core(rhs, jac, has_jac, x, p, tol, max_iter):
    """Damped Newton on F(., p) from ``x`` (updated in place). Returns (converged, ||F||, iterations)."""
    n = x.shape[0]
    f = np.empty(n)
    ftrial = np.empty(n)
    xtrial = np.empty(n)
    J = np.empty((n, n))
    piv = np.empty(n, dtype=np.int64)
    dx = np.empty(n)
    rhs(x, p, f)
    res = inf_norm(f)
    if not np.isfinite(res):
        return False, res, 0
    for it in range(1, max_iter + 1):
        jacobian(rhs, jac, has_jac, x, p, J)
        if lu_factor(J, piv) == 0:
            return False, res, it
        for i in range(n):
            dx[i] = -f[i]
        lu_solve(J, piv, dx)
        step_norm = inf_norm(dx)
        if not np.isfinite(step_norm):
            return False, res, it
        lam = 1.0
        accepted = False
        for _ in range(11):
            for i in range(n):
                xtrial[i] = x[i] + lam * dx[i]
            rhs(xtrial, p, ftrial)
            rt = inf_norm(ftrial)
            if np.isfinite(rt) and (rt < res or rt <= tol):
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            # take the full step anyway (Newton may need to climb out of a shallow region)
            for i in range(n):
                xtrial[i] = x[i] + dx[i]
            rhs(xtrial, p, ftrial)
            rt = inf_norm(ftrial)
            if not np.isfinite(rt):
                return False, res, it
        for i in range(n):
            x[i] = xtrial[i]
            f[i] = ftrial[i]
        res = rt
        if res <= tol and (lam * step_norm <= tol * max(1.0, inf_norm(x)) or res <= 1e-2 * tol):
            return True, res, it
    return res <= tol, res, max_iter


@njit(
    types.Tuple((types.boolean, types.float64, types.int64))(
        RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, types.float64, types.int64
    ),
    cache=True,
)
def newton_entry(rhs, jac, has_jac, x, p, tol, max_iter):
    """Python-callable :func:`newton_core` (explicit signature, cached)."""
    return newton_core(rhs, jac, has_jac, x, p, tol, max_iter)


def newton_equilibrium(funcs, x0, p, tol=1e-10, max_iter=50) -> NewtonResult:
    """Solve F(x, p) = 0 for x from ``x0`` by damped Newton (``funcs``: ModelFunctions)."""
    x = np.array(x0, dtype=np.float64, copy=True)
    pp = np.ascontiguousarray(p, dtype=np.float64)
    conv, res, it = newton_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), x, pp, float(tol), int(max_iter))
    return NewtonResult(x, bool(conv), float(res), int(it))
