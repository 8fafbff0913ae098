"""Points where a control surface reaches its deflection limit along an equilibrium branch.

A model with limited surfaces supplies ``margins(x, p, out)`` (the RHS signature of
:mod:`signatures`, ``out`` of length m), one margin per limit, e.g. upper_j - command_j and
command_j - lower_j: positive while the surface is inside its limits, zero where it reaches one. With smoothed saturations the
branch stays differentiable there but turns sharply (the paper's "sharp fold", Goman &
Khramtsovsky 1998, sec. 2(b)), so these points are reported like special points.

On a branch u_i = (x_i, lambda_i) a sign change of margin_j between u_i and u_{i+1} is located
by Newton's method on the extended system (n + 1 equations, n + 1 unknowns)

    F(x, lambda) = 0,    margin_j(x, lambda) = 0,

started from the secant estimate u_i + theta (u_{i+1} - u_i), theta = g_i / (g_i - g_{i+1}).
The Jacobian of F is the model's (analytic or central differences); the derivatives of F in
lambda and of margin_j are central differences. Everything runs in numba; no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, types

from ..core.derivatives import FD_STEP, jacobian, param_derivative
from ..core.linalg import lu_factor, lu_solve
from ..core.signatures import F64_1D, F64_2D, JAC_TYPE, RHS_TYPE


@njit(types.void(RHS_TYPE, F64_2D, F64_1D, types.int64, F64_2D), cache=True)
def margins_along(margins, U, p, k, out):
    """out[i, :] = margins(x_i, p with p[k] = lambda_i) for the rows u_i = (x_i, lambda_i) of U."""
    n = U.shape[1] - 1
    pp = p.copy()
    x = np.empty(n)
    g = np.empty(out.shape[1])
    for i in range(U.shape[0]):
        for a in range(n):
            x[a] = U[i, a]
        pp[k] = U[i, n]
        margins(x, pp, g)
        for j in range(out.shape[1]):
            out[i, j] = g[j]


@njit(cache=True)
def _margin_value(margins, x, p, j, g):
    margins(x, p, g)
    return g[j]


@njit(
    types.Tuple((types.boolean, types.float64, types.int64))(
        RHS_TYPE, JAC_TYPE, types.boolean, RHS_TYPE, types.int64, types.int64, F64_1D, F64_1D, types.int64,
        types.float64, types.int64,
    ),
    cache=True,
)
def locate_limit_point(rhs, jac, has_jac, margins, n_margins, j, u, p, k, tol, max_iter):
    """Newton on (F(x, lambda), margin_j(x, lambda)) = 0 from u = (x, lambda), updated in place.

    Returns (converged, max(||F||_inf, |margin_j|), iterations). Converged when the residual
    is <= tol and the last update is <= tol * max(1, ||u||_inf).
    """
    n = u.shape[0] - 1
    pp = p.copy()
    x = np.empty(n)
    f = np.empty(n)
    fl = np.empty(n)
    g = np.empty(n_margins)
    A = np.empty((n + 1, n + 1))
    Jx = np.empty((n, n))
    rhsv = np.empty(n + 1)
    piv = np.empty(n + 1, dtype=np.int64)
    xh = np.empty(n)
    res = np.inf
    for it in range(max_iter + 1):
        for a in range(n):
            x[a] = u[a]
        pp[k] = u[n]
        rhs(x, pp, f)
        gj = _margin_value(margins, x, pp, j, g)
        res = abs(gj)
        for a in range(n):
            res = max(res, abs(f[a]))
        if not np.isfinite(res):
            return False, res, it
        if it == max_iter:
            break
        jacobian(rhs, jac, has_jac, x, pp, Jx)
        param_derivative(rhs, x, pp, k, fl)
        for a in range(n):
            for b in range(n):
                A[a, b] = Jx[a, b]
            A[a, n] = fl[a]
            rhsv[a] = -f[a]
        rhsv[n] = -gj
        # row n: gradient of margin_j by central differences (x components, then lambda)
        for b in range(n + 1):
            h = FD_STEP * max(1.0, abs(u[b]))
            for a in range(n):
                xh[a] = x[a]
            if b < n:
                xh[b] = x[b] + h
                gp = _margin_value(margins, xh, pp, j, g)
                xh[b] = x[b] - h
                gm = _margin_value(margins, xh, pp, j, g)
            else:
                pp[k] = u[n] + h
                gp = _margin_value(margins, xh, pp, j, g)
                pp[k] = u[n] - h
                gm = _margin_value(margins, xh, pp, j, g)
                pp[k] = u[n]
            A[n, b] = (gp - gm) / (2.0 * h)
        if lu_factor(A, piv) == 0:
            return False, res, it
        lu_solve(A, piv, rhsv)
        step = 0.0
        scale = 1.0
        for a in range(n + 1):
            u[a] += rhsv[a]
            step = max(step, abs(rhsv[a]))
            scale = max(scale, abs(u[a]))
        if not np.isfinite(step):
            return False, res, it
        if step <= tol * scale:
            for a in range(n):
                x[a] = u[a]
            pp[k] = u[n]
            rhs(x, pp, f)
            res = abs(_margin_value(margins, x, pp, j, g))
            for a in range(n):
                res = max(res, abs(f[a]))
            return res <= tol, res, it + 1
    return res <= tol, res, max_iter


@dataclass
class LimitCrossing:
    """A surface at its limit on a branch: between rows ``index`` and ``index + 1``."""

    index: int
    margin_index: int
    u: np.ndarray  # (x, lambda) located (or the secant estimate when not located)
    located: bool
    residual: float


def branch_margins(margins, n_margins: int, points: np.ndarray, p: np.ndarray, k: int) -> np.ndarray:
    """(m, n_margins) margins at the rows of a branch ``points`` (m, n + 1)."""
    out = np.empty((points.shape[0], n_margins))
    if points.shape[0]:
        margins_along(margins, np.ascontiguousarray(points, dtype=np.float64),
                      np.ascontiguousarray(p, dtype=np.float64), int(k), out)
    return out


def find_limit_crossings(funcs, margins, n_margins: int, points: np.ndarray, p: np.ndarray, k: int,
                         values: np.ndarray | None = None, *, tol: float = 1e-10,
                         max_iter: int = 20) -> list[LimitCrossing]:
    """Every sign change of a margin between consecutive branch rows, located by Newton.

    ``values`` are the margins at the rows (from :func:`branch_margins` when None). A crossing
    whose Newton iteration fails or leaves the bracketing segment keeps its secant estimate
    with ``located = False``.
    """
    if values is None:
        values = branch_margins(margins, n_margins, points, p, k)
    pp = np.ascontiguousarray(p, dtype=np.float64)
    found = []
    for j in range(n_margins):
        g = values[:, j]
        for i in np.nonzero((g[:-1] > 0.0) != (g[1:] > 0.0))[0]:
            g0, g1 = float(g[i]), float(g[i + 1])
            if not (np.isfinite(g0) and np.isfinite(g1)):
                continue
            theta = g0 / (g0 - g1)
            guess = points[i] + theta * (points[i + 1] - points[i])
            u = np.array(guess, dtype=np.float64)
            ok, res, _ = locate_limit_point(funcs.rhs, funcs.jac, bool(funcs.has_jac), margins, int(n_margins),
                                            int(j), u, pp, int(k), float(tol), int(max_iter))
            seg = np.linalg.norm(points[i + 1] - points[i])
            if not ok or np.linalg.norm(u - guess) > 2.0 * seg + 1e-12:
                u, ok = np.array(guess), False
            found.append(LimitCrossing(int(i), j, u, bool(ok), float(res)))
    found.sort(key=lambda c: (c.index, c.margin_index))
    return found
