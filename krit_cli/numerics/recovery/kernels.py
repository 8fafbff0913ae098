"""numba kernels of the recovery descent: one equilibrium point with everything eq. (5.3)
needs (Goman & Khramtsovsky 1998, section 5).

At an equilibrium F(x, delta) = 0 with F_x nonsingular the implicit function x(delta) has
dx/d(delta) = -F_x^{-1} F_delta, and the reduced gradient of W(x(delta), delta) is

    g = dW/d(delta) = W_delta + W_x dx/d(delta) = W_delta - W_x F_x^{-1} F_delta,

so eq. (5.3), d(delta) = k [W_x F_x^{-1} F_delta - W_delta] = -k g, is steepest descent of W
on the manifold. F_x is the model's analytic Jacobian or central differences; F_delta, W_x and
W_delta are central differences with the steps of :mod:`krit_cli.numerics.core.derivatives`
(truncation + rounding about 1e-10 relative for smooth functions).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

from ..core.derivatives import FD_STEP, jacobian, param_derivative
from ..core.linalg import eigvals_real, lu_factor, lu_logdet, lu_solve
from ..core.signatures import C128_1D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE


@njit(cache=True)
def _w(wfun, x, p, buf):
    wfun(x, p, buf)
    return buf[0]


@njit(cache=True)
def objective_gradients(wfun, x, p, idx, wx, wd):
    """W(x, p), W_x into ``wx`` and W_delta (the parameters ``idx``) into ``wd`` (central differences)."""
    buf = np.empty(1)
    w0 = _w(wfun, x, p, buf)
    xs = x.copy()
    for i in range(x.shape[0]):
        h = FD_STEP * max(1.0, abs(x[i]))
        xs[i] = x[i] + h
        wp = _w(wfun, xs, p, buf)
        xs[i] = x[i] - h
        wm = _w(wfun, xs, p, buf)
        xs[i] = x[i]
        wx[i] = (wp - wm) / (2.0 * h)
    ps = p.copy()
    for j in range(idx.shape[0]):
        k = idx[j]
        h = FD_STEP * max(1.0, abs(p[k]))
        ps[k] = p[k] + h
        wp = _w(wfun, x, ps, buf)
        ps[k] = p[k] - h
        wm = _w(wfun, x, ps, buf)
        ps[k] = p[k]
        wd[j] = (wp - wm) / (2.0 * h)
    return w0


@njit(cache=True)
def point_core(rhs, jac, has_jac, wfun, x, p, idx, J, Xd, g, ev):
    """Everything eq. (5.3) needs at the equilibrium (x, p).

    Writes J = F_x, Xd = dx/d(delta) = -F_x^{-1} F_delta (n x m), g = reduced gradient (m),
    ev = eigenvalues of F_x. Returns (ok, W, sign det F_x, log|det F_x|); ok is False when
    F_x is singular or a derivative is not finite.
    """
    n = x.shape[0]
    m = idx.shape[0]
    jacobian(rhs, jac, has_jac, x, p, J)
    col = np.empty(n)
    for j in range(m):
        param_derivative(rhs, x, p, idx[j], col)
        for i in range(n):
            Xd[i, j] = -col[i]
    wx = np.empty(n)
    wd = np.empty(m)
    w = objective_gradients(wfun, x, p, idx, wx, wd)
    eigvals_real(J, ev)
    LU = J.copy()
    piv = np.empty(n, dtype=np.int64)
    parity = lu_factor(LU, piv)
    sign, logdet = lu_logdet(LU, parity)
    if parity == 0:
        return False, w, 0.0, -np.inf
    for j in range(m):
        for i in range(n):
            col[i] = Xd[i, j]
        lu_solve(LU, piv, col)
        for i in range(n):
            Xd[i, j] = col[i]
    ok = np.isfinite(w)
    for j in range(m):
        s = wd[j]
        for i in range(n):
            s += wx[i] * Xd[i, j]
        g[j] = s
        ok = ok and np.isfinite(s)
    return ok, w, sign, logdet


@njit(
    types.Tuple((types.boolean, types.float64, types.float64, types.float64))(
        RHS_TYPE, JAC_TYPE, types.boolean, RHS_TYPE, F64_1D, F64_1D, I64_1D, F64_2D, F64_2D, F64_1D, C128_1D
    ),
    cache=True,
)
def point_entry(rhs, jac, has_jac, wfun, x, p, idx, J, Xd, g, ev):
    """Python-callable :func:`point_core` (explicit signature, cached)."""
    return point_core(rhs, jac, has_jac, wfun, x, p, idx, J, Xd, g, ev)


@njit(types.float64(RHS_TYPE, F64_1D, F64_1D), cache=True)
def objective_entry(wfun, x, p):
    """W(x, p) (Python-callable)."""
    buf = np.empty(1)
    wfun(x, p, buf)
    return buf[0]
