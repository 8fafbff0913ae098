"""Location of a fold of the equilibrium manifold along a straight line in the controls.

On the line delta(s) = delta_0 + s d the equilibria form a curve; a fold (limit point) is a
regular solution of the Moore-Spence extended system (Moore & Spence, SIAM J. Numer. Anal. 17,
1980; Govaerts, *Numerical Methods for Bifurcations of Dynamical Equilibria*, sec. 4.3)

    F(x, delta(s)) = 0,   F_x(x, delta(s)) v = 0,   l.v - 1 = 0,

in the 2n + 1 unknowns (x, s, v). Newton with a central-difference Jacobian of this system
(second derivatives of F by differences of F_x: about 1e-7 relative, enough for the
quadratically convergent residual test on F and F_x v at tolerance ``tol``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..core.derivatives import jacobian_entry


class FoldPoint(NamedTuple):
    ok: bool
    x: np.ndarray
    s: float
    v: np.ndarray
    residual: float
    iterations: int
    message: str


def _system(funcs, p0, idx, d, n):
    rhs, jac, has_jac = funcs
    J = np.empty((n, n))
    f = np.empty(n)

    def G(y, ell):
        x = np.ascontiguousarray(y[:n])
        s = y[n]
        v = y[n + 1:]
        p = p0.copy()
        p[idx] += s * d
        rhs(x, p, f)
        jacobian_entry(rhs, jac, has_jac, x, p, J)
        return np.concatenate([f, J @ v, [ell @ v - 1.0]])

    return G


def locate_fold(funcs, x0, p0, idx, d, *, s0: float = 0.0, v0=None, tol: float = 1e-10,
                max_iter: int = 30) -> FoldPoint:
    """Fold of F(x, p0 + s d) = 0 (in the parameters ``idx``) near (x0, s0) by Moore-Spence Newton.

    ``v0``: guess of the null vector (default: the eigenvector of F_x(x0) of the smallest |eigenvalue|).
    Converged when the residual of the extended system is <= tol and the last Newton step is
    <= 1e-8 relative. No I/O.
    """
    rhs, jac, has_jac = funcs
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    p0 = np.ascontiguousarray(p0, dtype=np.float64)
    idx = np.asarray(idx, dtype=np.int64)
    d = np.asarray(d, dtype=np.float64)
    n = x0.size
    if v0 is None:
        p = p0.copy()
        p[idx] += s0 * d
        J = np.empty((n, n))
        jacobian_entry(rhs, jac, has_jac, x0, p, J)
        w, V = np.linalg.eig(J)
        k = int(np.argmin(np.abs(w)))
        v0 = np.real(V[:, k]) if abs(w[k].imag) < 1e-12 else np.real(V[:, k])
    v0 = np.asarray(v0, dtype=np.float64)
    v0 = v0 / np.linalg.norm(v0)
    ell = v0.copy()
    G = _system(funcs, p0, idx, d, n)
    y = np.concatenate([x0, [s0], v0])
    N = y.size
    r = G(y, ell)
    res = float(np.max(np.abs(r)))
    for it in range(1, max_iter + 1):
        A = np.empty((N, N))
        for j in range(N):
            h = 1e-6 * max(1.0, abs(y[j]))
            yp = y.copy()
            yp[j] += h
            ym = y.copy()
            ym[j] -= h
            A[:, j] = (G(yp, ell) - G(ym, ell)) / (2.0 * h)
        try:
            dy = np.linalg.solve(A, -r)
        except np.linalg.LinAlgError:
            return FoldPoint(False, y[:n], float(y[n]), y[n + 1:], res, it, "singular extended system")
        if not np.all(np.isfinite(dy)):
            return FoldPoint(False, y[:n], float(y[n]), y[n + 1:], res, it, "non-finite Newton step")
        y = y + dy
        r = G(y, ell)
        res = float(np.max(np.abs(r)))
        if res <= tol and np.max(np.abs(dy)) <= 1e-8 * max(1.0, np.max(np.abs(y))):
            return FoldPoint(True, y[:n].copy(), float(y[n]), y[n + 1:].copy(), res, it, "")
    return FoldPoint(False, y[:n], float(y[n]), y[n + 1:], res, max_iter,
                     f"Moore-Spence Newton did not converge (residual {res:.3g})")
