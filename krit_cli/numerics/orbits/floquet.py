"""Floquet multipliers of periodic orbits and the cycle-bifurcation test functions.

The multipliers are the eigenvalues of the monodromy matrix M = Phi(T), the fundamental
solution of the variational equation y' = f_x(x(t), p) y over one period (Floquet 1883).
One multiplier is always 1 (the trivial multiplier, along x'(0)); its computed distance
from 1 measures the accuracy of the whole computation (AUTO, Doedel et al. 1991: do not
label stability changes when |mu_triv - 1| > 1e-2).

Test functions (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., sec. 10.3;
ALGORITHMS.md):

* period doubling PD: det(M + I) = prod(mu_i + 1), here scaled as
  prod (mu_i + 1) / (1 + |mu_i|) so that it stays O(1) for strongly unstable orbits;
* Neimark-Sacker NS: prod over complex pairs of (|mu|^2 - 1) / (|mu|^2 + 1);
* fold / branch point of cycles: a second multiplier at +1, prod over non-trivial
  multipliers of (mu_i - 1) / (1 + |mu_i|).
"""

import numpy as np
from numba import njit

from ..core.signatures import C128_1D, F64_2D
from numba import types

#: |Im mu| below this (relative to 1 + |mu|) counts as a real multiplier.
REAL_TOL = 1e-9


@njit(cache=True)
def _multipliers_2x2(M):
    """Eigenvalues of a real 2 x 2 matrix from its characteristic polynomial
    mu^2 - tr mu + det = 0 (real roots by the cancellation-free pair q = tr/2 + sign(tr)
    sqrt(disc), det / q), sorted by modulus, largest first."""
    out = np.empty(2, dtype=np.complex128)
    a, b, c, d = M[0, 0], M[0, 1], M[1, 0], M[1, 1]
    h = 0.5 * (a + d)
    det = a * d - b * c
    # disc = h^2 - det = ((a - d)/2)^2 + b c, without cancelling h^2 against det
    disc = (0.5 * (a - d)) ** 2 + b * c
    if disc >= 0.0:
        sq = np.sqrt(disc)
        q = h + sq if h >= 0.0 else h - sq
        r1 = q
        r2 = det / q if q != 0.0 else 0.0
        if abs(r2) > abs(r1):
            r1, r2 = r2, r1
        out[0] = complex(r1, 0.0)
        out[1] = complex(r2, 0.0)
    else:
        im = np.sqrt(-disc)
        out[0] = complex(h, im)
        out[1] = complex(h, -im)
    return out


@njit(cache=True)
def multipliers_of(M):
    """Eigenvalues of the real monodromy matrix ``M``, sorted by modulus, largest first
    (closed form for n = 2, LAPACK geev otherwise)."""
    n = M.shape[0]
    if not np.all(np.isfinite(M)):
        return np.full(n, complex(np.nan, np.nan))
    if n == 2:
        out = _multipliers_2x2(M)
        for i in range(n):
            if abs(out[i].imag) <= REAL_TOL * (1.0 + abs(out[i])):
                out[i] = complex(out[i].real, 0.0)
        return out
    Mc = np.empty((n, n), dtype=np.complex128)
    for i in range(n):
        for j in range(n):
            Mc[i, j] = M[i, j]
    ev = np.linalg.eigvals(Mc)
    mod = np.empty(n)
    for i in range(n):
        mod[i] = -abs(ev[i])
    order = np.argsort(mod, kind="mergesort")
    out = np.empty(n, dtype=np.complex128)
    for i in range(n):
        out[i] = ev[order[i]]
    # make conjugate pairs exact and real multipliers exactly real
    for i in range(n):
        if abs(out[i].imag) <= REAL_TOL * (1.0 + abs(out[i])):
            out[i] = complex(out[i].real, 0.0)
    return out


@njit(cache=True)
def trivial_index(mu):
    """Index of the multiplier closest to +1 (the trivial multiplier)."""
    best = 0
    dbest = np.inf
    for i in range(mu.shape[0]):
        d = abs(mu[i] - 1.0)
        if d < dbest:
            dbest = d
            best = i
    return best


@njit(cache=True)
def is_stable(mu, itriv):
    """True if every non-trivial multiplier lies strictly inside the unit circle."""
    for i in range(mu.shape[0]):
        if i != itriv and abs(mu[i]) >= 1.0:
            return False
    return True


@njit(cache=True)
def n_unstable(mu, itriv):
    """Number of non-trivial multipliers with |mu| > 1."""
    c = 0
    for i in range(mu.shape[0]):
        if i != itriv and abs(mu[i]) > 1.0:
            c += 1
    return c


@njit(cache=True)
def pd_test(mu):
    """Scaled det(M + I) = prod (mu_i + 1)/(1 + |mu_i|): changes sign where a real mu crosses -1."""
    acc = complex(1.0, 0.0)
    for i in range(mu.shape[0]):
        acc *= (mu[i] + 1.0) / (1.0 + abs(mu[i]))
    return acc.real


@njit(cache=True)
def ns_test(mu):
    """(prod over complex pairs (|mu|^2 - 1)/(|mu|^2 + 1), number of pairs): NS where it changes sign."""
    acc = 1.0
    npairs = 0
    for i in range(mu.shape[0]):
        if mu[i].imag > REAL_TOL * (1.0 + abs(mu[i])):
            m2 = abs(mu[i]) ** 2
            acc *= (m2 - 1.0) / (m2 + 1.0)
            npairs += 1
    return acc, npairs


@njit(cache=True)
def fold_test(mu, itriv):
    """prod over non-trivial multipliers (mu_i - 1)/(1 + |mu_i|): zero at a fold or branch point of cycles."""
    acc = complex(1.0, 0.0)
    for i in range(mu.shape[0]):
        if i != itriv:
            acc *= (mu[i] - 1.0) / (1.0 + abs(mu[i]))
    return acc.real


@njit(types.Tuple((C128_1D, types.int64, types.float64))(F64_2D), cache=True)
def floquet_entry(M):
    """Python-callable: (multipliers sorted by modulus, index of the trivial one, |mu_triv - 1|)."""
    mu = multipliers_of(M)
    it = trivial_index(mu)
    return mu, it, abs(mu[it] - 1.0)
