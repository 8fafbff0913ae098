"""Small dense linear algebra inside numba (n up to ~40), free of LAPACK call overhead.

LU factorisation with partial pivoting (Golub & Van Loan, *Matrix Computations*, 4th ed.,
alg. 3.4.1), triangular solves, and the sign / log-magnitude of the determinant from the
LU factors. The functions are generic over float64 and complex128 arrays (numba
specialises them lazily; all cached). :func:`eigvals_real`: real nonsymmetric eigenvalues
(LAPACK dgeev).
"""

import numpy as np
from numba import njit, types
from . import jitcache  # noqa: F401  (tree-stamped numba cache, before any cached definition)
from numba.np.linalg import _LAPACK, ensure_lapack


@njit(cache=True)
def inf_norm(v):
    """max_i |v_i|, NaN if any entry is NaN."""
    m = 0.0
    for i in range(v.shape[0]):
        a = abs(v[i])
        if not (a <= m):  # also propagates NaN
            m = a
    return m


@njit(cache=True)
def lu_factor(A, piv):
    """In-place LU of the square ``A`` (PA = LU, unit lower L) with row pivots in ``piv``.

    Returns the permutation parity (+1/-1), or 0 if a pivot is zero or not finite (singular,
    or NaN/inf in ``A``).
    """
    n = A.shape[0]
    parity = 1
    for k in range(n):
        p = k
        amax = abs(A[k, k])
        for i in range(k + 1, n):
            a = abs(A[i, k])
            if a > amax:
                amax = a
                p = i
        piv[k] = p
        if not (amax > 0.0) or not np.isfinite(amax):
            return 0
        if p != k:
            parity = -parity
            for j in range(n):
                t = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = t
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            A[i, k] *= inv
            l = A[i, k]
            if l != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= l * A[k, j]
    return parity


@njit(cache=True)
def lu_solve(LU, piv, b):
    """Solve A x = b in place in ``b`` from the factors of :func:`lu_factor`.

    Column-oriented (axpy) substitution: independent multiply-adds rather than
    latency-bound dot products, and zero entries of the right-hand side are skipped.
    """
    n = LU.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            t = b[k]
            b[k] = b[p]
            b[p] = t
    for j in range(n):
        bj = b[j]
        if bj != 0.0:
            for i in range(j + 1, n):
                b[i] -= LU[i, j] * bj
    for j in range(n - 1, -1, -1):
        bj = b[j] / LU[j, j]
        b[j] = bj
        if bj != 0.0:
            for i in range(j):
                b[i] -= LU[i, j] * bj


@njit(cache=True)
def lu_logdet(LU, parity):
    """(sign, log|det A|) from LU factors of a real matrix; (0, -inf) if singular."""
    if parity == 0:
        return 0.0, -np.inf
    n = LU.shape[0]
    sign = float(parity)
    logabs = 0.0
    for i in range(n):
        d = LU[i, i]
        if d < 0.0:
            sign = -sign
        logabs += np.log(abs(d))
    return sign, logabs


@njit(cache=True)
def lu_det(LU, parity):
    """det A from LU factors (0 if singular)."""
    if parity == 0:
        return 0.0 * LU[0, 0]
    d = LU[0, 0] * parity
    for i in range(1, LU.shape[0]):
        d *= LU[i, i]
    return d


@njit(cache=True)
def solve(A, b):
    """x = A^{-1} b (copies; returns x and a flag that is False if A is singular)."""
    LU = A.copy()
    piv = np.empty(A.shape[0], dtype=np.int64)
    x = b.copy()
    parity = lu_factor(LU, piv)
    if parity == 0:
        return x, False
    lu_solve(LU, piv, x)
    ok = True
    for i in range(x.shape[0]):
        if not np.isfinite(abs(x[i])):
            ok = False
    return x, ok


@njit(cache=True)
def det(A):
    """det A by LU (copies A)."""
    LU = A.copy()
    piv = np.empty(A.shape[0], dtype=np.int64)
    parity = lu_factor(LU, piv)
    return lu_det(LU, parity)


# Real nonsymmetric eigenvalues by LAPACK dgeev through numba's own LAPACK bridge (the
# helper numba's np.linalg.eigvals uses). np.linalg.eigvals in numba refuses real input
# with complex eigenvalues, and the complex (zgeev) path costs ~4x more for n = 13.
ensure_lapack()
_RGEEV = _LAPACK().numba_ez_rgeev(types.float64)
_JOB_N = 78  # ord('N')
_KIND_D = 100  # ord('d')


@njit(cache=True)
def eigvals_real(A, ev):
    """Eigenvalues of the real square ``A`` into the complex ``ev`` (A is not modified).

    The C-ordered copy is A^T in LAPACK's column-major view, which has the same eigenvalues.
    Returns the LAPACK info code (0 on success); falls back to the complex path otherwise.
    """
    n = A.shape[0]
    a = A.copy()
    wr = np.empty(n)
    wi = np.empty(n)
    vl = np.empty(1)
    vr = np.empty(1)
    info = _RGEEV(_KIND_D, _JOB_N, _JOB_N, n, a.ctypes, n, wr.ctypes, wi.ctypes, vl.ctypes, 1, vr.ctypes, 1)
    if info != 0:
        Ac = np.empty((n, n), dtype=np.complex128)
        for i in range(n):
            for j in range(n):
                Ac[i, j] = A[i, j]
        w = np.linalg.eigvals(Ac)
        for i in range(n):
            ev[i] = w[i]
        return info
    for i in range(n):
        ev[i] = complex(wr[i], wi[i])
    # keep the buffers alive across the foreign call
    return info + 0 * (a.size + vl.size + vr.size)
