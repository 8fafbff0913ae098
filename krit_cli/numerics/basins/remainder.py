"""A Lyapunov ellipsoid of a stable equilibrium certified against the nonlinear remainder
(issue 10 item 3).

With d = x - x_e, A = df/dx(x_e), f(x_e + d) = A d + g(d), and V = d^T P d, A^T P + P A = -Q
(Q > 0), write P = L L^T (Cholesky), z = L^T d (so V = |z|^2) and

    B(z) = L^T (df/dx(x_e + L^-T z) - A) L^-T,     q = lambda_min(L^-1 Q L^-T) > 0.

By the mean value theorem g(d) = int_0^1 (df/dx(x_e + s d) - A) d ds, so on the ball |z| <= rho

    dV/dt = -z^T (L^-1 Q L^-T) z + 2 z^T L^T g(d) <= -(q - 2 beta(rho)) |z|^2,
    beta(rho) = sup_{|w| <= rho} ||B(w)||_2.

**Theorem.** If beta(rho) < q / 2, the ellipsoid V < rho^2 is positively invariant and every
trajectory starting in it converges to x_e, with V(t) <= V(0) exp(-(q - 2 beta) t) (Khalil,
*Nonlinear Systems*, 3rd ed., 2002, sec. 4.9, the region-of-attraction estimate from the
linearisation; Chesi, *Domain of Attraction*, Springer 2011, ch. 2).

**What the certificate assumes.** beta(rho) is not computed exactly (that would need an interval
extension of the model's right-hand side, which compiled models do not have): it is the largest
||B|| over samples (the z-axes, their pairwise diagonals and random directions, at radii
rho_max (1e-6 .. 1), geometric), and the level is accepted where

    (A)   sampled max ||B|| over |w| <= rho   <=   safety * q / 2     (safety <= 1, default 0.5),

i.e. the assumption is that the true supremum of the Jacobian deviation over the ball exceeds
the sampled maximum by at most the factor 1/safety. A Jacobian that jumps between samples
(tabulated data with kinks) by more than that breaks the assumption; a model without an analytic
Jacobian is differentiated by central differences (their error adds to ||B||). Under (A) the
theorem applies with beta = sampled max / safety. This is a sampled certificate with a stated
assumption, not a proof; it is far stronger than sampling dV/dt itself (it bounds the whole
remainder through its derivative, so a violation between samples needs a Jacobian jump larger
than the margin (1/safety - 1) * sampled max). No file I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, types

from ..core.derivatives import jacobian
from ..core.signatures import F64_1D, F64_2D, JAC_TYPE, RHS_TYPE

F64_3D = types.float64[:, :, ::1]

ASSUMPTION = ("(A): the supremum of ||L^T (df/dx - A) L^-T||_2 over the ellipsoid is at most the sampled maximum "
              "divided by the safety factor")


@njit(types.void(RHS_TYPE, JAC_TYPE, types.boolean, F64_2D, F64_1D, F64_3D), cache=True)
def jacobian_batch(rhs, jac, has_jac, X, p, out):
    """df/dx at every row of X (m, n) into out (m, n, n) (analytic, or central differences)."""
    for k in range(X.shape[0]):
        jacobian(rhs, jac, has_jac, X[k].copy(), p, out[k])


@dataclass
class RemainderCertificate:
    """Level c = rho^2 of V = d^T P d certified under assumption (A) (module docstring); ``q``,
    ``beta`` (sampled max ||B|| up to rho), ``rate`` = q - 2 beta / safety (lower bound of the
    decay rate of V under (A)), ``samples`` (Jacobians evaluated), ``limited_by`` ('remainder':
    the bound reached safety q / 2 just beyond rho; 'r_max': the sampled ball)."""

    level: float
    rho: float
    q: float
    beta: float
    rate: float
    safety: float
    samples: int
    limited_by: str
    assumption: str = ASSUMPTION


def _directions(n: int, n_random: int, seed: int) -> np.ndarray:
    dirs = [np.eye(n), -np.eye(n)]
    if 1 < n <= 20:
        i, j = np.triu_indices(n, 1)
        for s in (1.0, -1.0):
            d = np.zeros((i.size, n))
            d[np.arange(i.size), i] = 1.0
            d[np.arange(i.size), j] = s
            dirs += [d / math.sqrt(2.0), -d / math.sqrt(2.0)]
    if n > 1 and n_random:
        g = np.random.default_rng(seed).standard_normal((n_random, n))
        dirs.append(g / np.linalg.norm(g, axis=1)[:, None])
    return np.ascontiguousarray(np.vstack(dirs))


def certified_level(funcs, xe, p, A, P, Q, *, r_max: float, safety: float = 0.5, n_random: int = 400,
                    n_radii: int = 48, seed: int = 0) -> RemainderCertificate:
    """The largest sampled rho with (A) (module docstring), rho <= r_max sqrt(lambda_min(P))
    (the ellipsoid inside the ball |d| <= r_max): the certified level c = rho^2 of V = d^T P d.
    ``Q`` = -(A^T P + P A) (positive definite)."""
    xe = np.ascontiguousarray(xe, dtype=np.float64)
    p = np.ascontiguousarray(p, dtype=np.float64)
    n = xe.shape[0]
    Lc = np.linalg.cholesky(0.5 * (P + P.T))
    Li = np.linalg.inv(Lc)  # L^-1; L^-T = Li.T
    Qt = Li @ (0.5 * (Q + Q.T)) @ Li.T
    q = float(np.linalg.eigvalsh(0.5 * (Qt + Qt.T)).min())
    if not q > 0:
        raise ValueError("Q = -(A^T P + P A) is not positive definite")
    rho_max = float(r_max * math.sqrt(np.linalg.eigvalsh(P).min()))
    dirs = _directions(n, n_random, seed)
    D = dirs @ Li  # rows: d = L^-T z for unit z (z^T L^-1 = (L^-T z)^T)
    radii = rho_max * np.geomspace(1e-6, 1.0, n_radii)
    limit = safety * 0.5 * q
    beta = 0.0
    rho = 0.0
    samples = 0
    J = np.empty((dirs.shape[0], n, n))
    for r in radii:
        X = np.ascontiguousarray(xe + r * D)
        jacobian_batch(funcs.rhs, funcs.jac, bool(funcs.has_jac), X, p, J)
        samples += X.shape[0]
        Bm = Lc.T @ (J - A) @ Li.T  # L^T (J - A) L^-T, batched
        if not np.all(np.isfinite(Bm)):
            return RemainderCertificate(rho * rho, rho, q, beta, q - 2.0 * beta / safety, safety, samples, "remainder")
        b = float(np.linalg.norm(Bm, 2, axis=(1, 2)).max())
        if max(beta, b) >= limit:
            return RemainderCertificate(rho * rho, rho, q, beta, q - 2.0 * beta / safety, safety, samples, "remainder")
        beta = max(beta, b)
        rho = float(r)
    return RemainderCertificate(rho * rho, rho, q, beta, q - 2.0 * beta / safety, safety, samples, "r_max")


def modal_lyapunov(A):
    """P = T^-T T^-1, T the real modal matrix of A whose column pair of a complex eigenvector
    v = a + i b (|v| = 1) is sqrt(2) (a, b) (one scale for both, so that T^-1 A T is block
    diagonal with blocks [[sigma, omega], [-omega, sigma]]): V = |T^-1 d|^2 then has
    dV/dt = 2 sum sigma_k |z_k|^2 for the linear part, i.e. A^T P + P A = -Q with
    q = lambda_min(L^-1 Q L^-T) = 2 min |sigma_k|, the best possible. None when A is defective."""
    w, V = np.linalg.eig(A)
    n = A.shape[0]
    cols = []
    used = np.zeros(n, dtype=bool)
    for k in range(n):
        if used[k]:
            continue
        used[k] = True
        v = V[:, k]
        if abs(w[k].imag) <= 1e-12 * max(1.0, abs(w[k])):
            cols.append(v.real / np.linalg.norm(v.real))
            continue
        j = next((j for j in range(k + 1, n) if not used[j] and abs(w[j] - np.conj(w[k])) <= 1e-9 * abs(w[k])), None)
        if j is None:
            return None
        used[j] = True
        v = v / np.linalg.norm(v)
        cols += [math.sqrt(2.0) * v.real, math.sqrt(2.0) * v.imag]
    T = np.array(cols).T
    if len(cols) != n or not np.linalg.cond(T) < 1e8:
        return None
    Ti = np.linalg.inv(T)
    P = Ti.T @ Ti
    return np.ascontiguousarray(0.5 * (P + P.T))


def best_certificate(funcs, xe, p, A, *, r_max: float, safety: float = 0.5, n_random: int = 400, n_radii: int = 48):
    """(P, RemainderCertificate) of the larger certified ellipsoid (volume) of two quadratic
    forms: A^T P + P A = -I and :func:`modal_lyapunov`; (None, None) when neither applies."""
    from scipy.linalg import solve_continuous_lyapunov

    n = A.shape[0]
    cands = [solve_continuous_lyapunov(A.T, -np.eye(n))]
    Pm = modal_lyapunov(A)
    if Pm is not None:
        cands.append(Pm)
    best = (None, None, -np.inf)
    for P in cands:
        P = np.ascontiguousarray(0.5 * (P + P.T))
        Q = -(A.T @ P + P @ A)
        try:
            if not np.linalg.eigvalsh(P).min() > 0:
                continue
            c = certified_level(funcs, xe, p, A, P, Q, r_max=r_max, safety=safety, n_random=n_random, n_radii=n_radii)
        except (ValueError, np.linalg.LinAlgError):
            continue
        if c.level > 0:
            logvol = 0.5 * n * math.log(c.level) - 0.5 * float(np.sum(np.log(np.linalg.eigvalsh(P))))
            if logvol > best[2]:
                best = (P, c, logvol)
        elif best[0] is None:
            best = (P, c, -np.inf)
    return best[0], best[1]
