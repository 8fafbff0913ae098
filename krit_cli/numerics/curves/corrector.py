"""Moore-Penrose corrector on [G; t^T dz = 0] with the tangent refreshed at each iterate (Allgower &
Georg, *Introduction to Numerical Continuation Methods*, 2003) and the unit tangent of the curve."""

import numpy as np
from numba import njit

from ..core.linalg import inf_norm
from .borders import _solve_bordered_tangent
from .common import KIND_FOLD, _norm, _res_scale
from .system import _reduce, _system


@njit(cache=True)
def _correct(kind, rhs, jac, has_jac, z, t, p, ia, ib, Bb, Cb, sel, tol, max_it, z_ref, s_fix):
    """Newton on the curve from z (in place).

    s_fix < 0: Moore-Penrose corrector, t refreshed at every iterate (in place).
    s_fix >= 0: square system [G; t^T (z - z_ref) = s_fix] with t fixed (location).
    Converged when |dz|_inf <= tol (1 + |z|_inf) and |G|_inf <= tol _res_scale. Returns (ok, iterations).
    """
    n = Bb.shape[0]
    N = z.shape[0]
    nf = n + 1 if kind == KIND_FOLD else n + 4
    Gf = np.empty(nf)
    DGf = np.empty((nf, N))
    A = np.empty((n, n))
    V = np.empty((n, 2))
    W = np.empty((n, 2))
    Gm = np.empty((2, 2))
    G = np.empty(N - 1)
    DG = np.empty((N - 1, N))
    mg = np.empty(N - 1)
    for it in range(max_it):
        if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, True, Gf, DGf, A, V, W, Gm):
            return False, it
        _reduce(kind, n, Gf, DGf, sel, G, DG)
        for i in range(N - 1):
            mg[i] = -G[i]
        if s_fix < 0.0:
            dz, ok = _solve_bordered_tangent(DG, t, mg, 0.0)
        else:
            c = -s_fix
            for j in range(N):
                c += t[j] * (z[j] - z_ref[j])
            dz, ok = _solve_bordered_tangent(DG, t, mg, -c)
        if not ok:
            return False, it
        for j in range(N):
            z[j] += dz[j]
        if s_fix < 0.0:
            zero = np.zeros(N - 1)
            tn, ok = _solve_bordered_tangent(DG, t, zero, 1.0)
            if ok:
                nt = _norm(tn)
                for j in range(N):
                    t[j] = tn[j] / nt
        if inf_norm(dz) <= tol * (1.0 + inf_norm(z)):
            # residual at the updated point
            if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, False, Gf, DGf, A, V, W, Gm):
                return False, it + 1
            _reduce(kind, n, Gf, DGf, sel, G, DG)
            if inf_norm(G) <= tol * _res_scale(kind, A):
                return True, it + 1
        if not np.isfinite(inf_norm(z)):
            return False, it + 1
    return False, max_it


@njit(cache=True)
def _tangent(kind, rhs, jac, has_jac, z, t, p, ia, ib, Bb, Cb, sel):
    """Unit tangent at z, oriented along the given t (in place). Returns ok."""
    n = Bb.shape[0]
    N = z.shape[0]
    nf = n + 1 if kind == KIND_FOLD else n + 4
    Gf = np.empty(nf)
    DGf = np.empty((nf, N))
    A = np.empty((n, n))
    V = np.empty((n, 2))
    W = np.empty((n, 2))
    Gm = np.empty((2, 2))
    G = np.empty(N - 1)
    DG = np.empty((N - 1, N))
    if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, True, Gf, DGf, A, V, W, Gm):
        return False
    _reduce(kind, n, Gf, DGf, sel, G, DG)
    tn, ok = _solve_bordered_tangent(DG, t, np.zeros(N - 1), 1.0)
    if not ok:
        return False
    nt = _norm(tn)
    for j in range(N):
        t[j] = tn[j] / nt
    return True
