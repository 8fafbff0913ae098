"""Collocation tables for a degree m: Gauss-Legendre points and weights on [0, 1], Lagrange basis values
and derivatives at the collocation points (de Boor & Swartz, SIAM J. Numer. Anal. 10, 1973), cached per m;
evaluation of the Lagrange basis and the node times of a mesh."""

import functools
import math
import numpy as np
from numba import njit


@functools.lru_cache(maxsize=None)
def _collocation_matrices_cached(ncol: int):
    out = _collocation_matrices(ncol)
    for a in out:
        a.setflags(write=False)
    return out


def collocation_matrices(ncol: int):
    """Gauss points, weights, Lagrange basis L, its derivative D, m-th derivative constants
    (copies of a per-NCOL cache; see :func:`_collocation_matrices`)."""
    return tuple(a.copy() for a in _collocation_matrices_cached(int(ncol)))


def _collocation_matrices(ncol: int):
    """Gauss points z (m,), weights w (m,) on [0, 1], the Lagrange basis on m + 1 equally
    spaced nodes at the Gauss points L[k, i] = l_i(z_k), its derivative D[k, i] = l_i'(z_k),
    and the constants c_i = l_i^(m) of the m-th derivative."""
    if not 1 <= ncol <= 7:
        raise ValueError(f"ncol must be in 1..7, got {ncol}")
    zg, wg = np.polynomial.legendre.leggauss(ncol)
    z = 0.5 * (zg + 1.0)
    w = 0.5 * wg
    s = np.linspace(0.0, 1.0, ncol + 1)
    m1 = ncol + 1
    L = np.empty((ncol, m1))
    D = np.empty((ncol, m1))
    c = np.empty(m1)
    for i in range(m1):
        others = [s[q] for q in range(m1) if q != i]
        denom = np.prod([s[i] - o for o in others])
        c[i] = math.factorial(ncol) / denom
        for k in range(ncol):
            L[k, i] = np.prod([z[k] - o for o in others]) / denom
            acc = 0.0
            for a in range(len(others)):
                acc += np.prod([z[k] - others[b] for b in range(len(others)) if b != a])
            D[k, i] = acc / denom
    return z, w, L, D, c


@njit(cache=True)
def _lagrange_into(s, m, out):
    """Values l_i(s), i = 0..m, of the Lagrange basis on m + 1 equally spaced nodes in [0, 1]."""
    for i in range(m + 1):
        si = i / m
        v = 1.0
        for q in range(m + 1):
            if q != i:
                v *= (s - q / m) / (si - q / m)
        out[i] = v


@njit(cache=True)
def lagrange_eval(s, m):
    """Values l_i(s), i = 0..m, of the Lagrange basis on m + 1 equally spaced nodes in [0, 1]."""
    out = np.empty(m + 1)
    _lagrange_into(s, m, out)
    return out


@njit(cache=True)
def node_times(mesh, m):
    """Normalized times of the N m + 1 collocation nodes."""
    N = mesh.shape[0] - 1
    t = np.empty(N * m + 1)
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        for i in range(m):
            t[j * m + i] = mesh[j] + h * i / m
    t[N * m] = mesh[N]
    return t
