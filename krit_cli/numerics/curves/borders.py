"""The bordered systems of the minimally augmented fold and Hopf defining systems:
[[A, b], [c^T, 0]] [v; g] = [0; 1] (fold, M = A) and [[M, B], [C^T, 0]] [V; G] = [0; I_2] with
M = A^2 + kappa I (Hopf), their transposes, the initial borders and the border update
(b, c := w/|w|, v/|v|; B, C := orthonormalised W, V) (Govaerts, *Numerical Methods for Bifurcations
of Dynamical Equilibria*, SIAM 2000, ch. 4 and sec. 4.4; MATCONT)."""

import numpy as np
from numba import njit

from ..core.linalg import lu_factor, lu_solve
from .common import KIND_FOLD


@njit(cache=True)
def _critical_matrix(kind, A, kappa, out):
    """Into the leading n x n block of ``out``: A (fold curves) or A^2 + kappa I (Hopf curves)."""
    n = A.shape[0]
    if kind == KIND_FOLD:
        for i in range(n):
            for j in range(n):
                out[i, j] = A[i, j]
    else:
        for i in range(n):
            for j in range(n):
                s = 0.0
                for k in range(n):
                    s += A[i, k] * A[k, j]
                out[i, j] = s
            out[i, i] += kappa


@njit(cache=True)
def _bordered(A, kappa, kind, Bb, Cb, V, W, Gm):
    """Bordered solves (module doc). Fold: V[:, 0] = v, W[:, 0] = w, Gm[0, 0] = g.

    Hopf: M = A^2 + kappa I, V, W (n x 2), Gm (2 x 2). Returns False if the bordered matrix is singular.
    """
    n = A.shape[0]
    nb = 1 if kind == KIND_FOLD else 2
    K = np.zeros((n + nb, n + nb))
    _critical_matrix(kind, A, kappa, K)
    for i in range(n):
        for j in range(nb):
            K[i, n + j] = Bb[i, j]
            K[n + j, i] = Cb[i, j]
    Kt = K.T.copy()
    piv = np.empty(n + nb, dtype=np.int64)
    if lu_factor(K, piv) == 0:
        return False
    r = np.empty(n + nb)
    for j in range(nb):
        r[:] = 0.0
        r[n + j] = 1.0
        lu_solve(K, piv, r)
        for i in range(n):
            V[i, j] = r[i]
        for i in range(nb):
            Gm[i, j] = r[n + i]
    if lu_factor(Kt, piv) == 0:
        return False
    for j in range(nb):
        r[:] = 0.0
        r[n + j] = 1.0
        lu_solve(Kt, piv, r)
        for i in range(n):
            W[i, j] = r[i]
    for i in range(n):
        for j in range(nb):
            if not np.isfinite(V[i, j]) or not np.isfinite(W[i, j]):
                return False
    return True


@njit(cache=True)
def _update_borders(kind, V, W, Bb, Cb):
    """b, c := w/|w|, v/|v| (fold); B, C := Gram-Schmidt orthonormalised W, V (Hopf)."""
    n = V.shape[0]
    nb = 1 if kind == KIND_FOLD else 2
    for src in range(2):
        M = W if src == 0 else V
        D = Bb if src == 0 else Cb
        for j in range(nb):
            for i in range(n):
                D[i, j] = M[i, j]
            for k in range(j):
                s = 0.0
                for i in range(n):
                    s += D[i, k] * D[i, j]
                for i in range(n):
                    D[i, j] -= s * D[i, k]
            nn = 0.0
            for i in range(n):
                nn += D[i, j] * D[i, j]
            nn = np.sqrt(nn)
            if nn == 0.0 or not np.isfinite(nn):
                return False
            for i in range(n):
                D[i, j] /= nn
    return True


@njit(cache=True)
def _solve_bordered_tangent(DG, t, rhs_top, last):
    """Solve [DG; t^T] y = [rhs_top; last]; returns (y, ok)."""
    N = t.shape[0]
    K = np.empty((N, N))
    for i in range(N - 1):
        for j in range(N):
            K[i, j] = DG[i, j]
    for j in range(N):
        K[N - 1, j] = t[j]
    piv = np.empty(N, dtype=np.int64)
    y = np.empty(N)
    for i in range(N - 1):
        y[i] = rhs_top[i]
    y[N - 1] = last
    if lu_factor(K, piv) == 0:
        return y, False
    lu_solve(K, piv, y)
    for i in range(N):
        if not np.isfinite(y[i]):
            return y, False
    return y, True


@njit(cache=True)
def _init_borders(kind, A, kappa, Bb, Cb):
    """Initial borders from the SVD of A (fold) or A^2 + kappa I (Hopf): singular vectors of the smallest values."""
    n = A.shape[0]
    M = np.empty((n, n))
    _critical_matrix(kind, A, kappa, M)
    for i in range(n):
        for j in range(n):
            if not np.isfinite(M[i, j]):
                return False
    U, sv, Vh = np.linalg.svd(M)
    nb = 1 if kind == KIND_FOLD else 2
    for j in range(nb):
        for i in range(n):
            Bb[i, j] = U[i, n - 1 - j]
            Cb[i, j] = Vh[n - 1 - j, i]
    return True
