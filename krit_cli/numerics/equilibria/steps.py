"""Named steps of one pseudo-arclength step on H(u) = 0, u = (x, lambda): H and DH, the unit tangent
(Keller 1977), the Moore-Penrose corrector (Allgower & Georg 2003, sec. 5.2; MATCONT), the eigenvalue
test functions, the check for eigenvalue crossings the tests miss, detection of sign changes, storage."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..core.derivatives import jacobian
from ..core.linalg import eigvals_real, inf_norm, lu_det, lu_factor, lu_solve
from ..core.stability import default_stability_tol, stability_class
from .detect import hopf_test, param_column


@njit(cache=True)
def _dotw(a, b, w2):
    n = a.shape[0] - 1
    s = 0.0
    for i in range(n):
        s += a[i] * b[i]
    return s + w2 * a[n] * b[n]


@njit(cache=True)
def _H(rhs, u, n, k, x, p, out):
    for i in range(n):
        x[i] = u[i]
    p[k] = u[n]
    rhs(x, p, out)


@njit(cache=True)
def _DH(rhs, jac, has_jac, u, n, k, x, p, A, fp, fm, D):
    """D = [A | F_lambda] at u (A analytic or central differences, F_lambda central differences)."""
    for i in range(n):
        x[i] = u[i]
    p[k] = u[n]
    jacobian(rhs, jac, has_jac, x, p, A)
    param_column(rhs, x, p, k, fp, fm)
    for i in range(n):
        for j in range(n):
            D[i, j] = A[i, j]
        D[i, n] = fp[i]


@njit(cache=True)
def _tangent(D, v, w2, t, M, piv):
    """Unit tangent t from [D; v^T W] t = e_{n+1} (so v^T W t > 0). Returns (ok, det [D; t^T W])."""
    n = D.shape[0]
    for i in range(n):
        for j in range(n + 1):
            M[i, j] = D[i, j]
    for j in range(n):
        M[n, j] = v[j]
    M[n, n] = w2 * v[n]
    parity = lu_factor(M, piv)
    if parity == 0:
        return False, 0.0
    dm = lu_det(M, parity)
    for j in range(n + 1):
        t[j] = 0.0
    t[n] = 1.0
    lu_solve(M, piv, t)
    nrm = np.sqrt(_dotw(t, t, w2))
    if not np.isfinite(nrm) or nrm == 0.0:
        return False, 0.0
    for j in range(n + 1):
        t[j] /= nrm
    # [D; t^T W] = [I 0; c^T a][D; v^T W] with a = (t^T W t)/(v^T W t) = nrm
    return True, dm * nrm


@njit(cache=True)
def _corrector(rhs, jac, has_jac, u, v, n, k, x, p, w2, tol, max_it, A, fp, fm, D, M, piv, h, b1, b2):
    """Moore-Penrose corrector from u along the refreshed tangent v (both updated in place).

    Returns (code, iterations): code 0 converged, 1 not converged, 2 non-finite values.
    """
    N = n + 1
    dnorm = np.inf
    for it in range(max_it + 1):
        _H(rhs, u, n, k, x, p, h)
        res = inf_norm(h)
        if not np.isfinite(res):
            return 2, it
        if res <= tol and (dnorm <= np.sqrt(tol) * (1.0 + inf_norm(u)) or res <= 1e-3 * tol):
            return 0, it
        if it == max_it:
            break
        _DH(rhs, jac, has_jac, u, n, k, x, p, A, fp, fm, D)
        if not np.all(np.isfinite(D)):  # NaN/inf in the Jacobian: not a singular matrix, a NONFINITE model
            return 2, it
        for i in range(n):
            for j in range(N):
                M[i, j] = D[i, j]
        for j in range(n):
            M[n, j] = v[j]
        M[n, n] = w2 * v[n]
        if lu_factor(M, piv) == 0:
            return 1, it
        for i in range(n):
            b1[i] = h[i]
            s = 0.0
            for j in range(N):
                s += D[i, j] * v[j]
            b2[i] = s
        b1[n] = 0.0
        b2[n] = 0.0
        lu_solve(M, piv, b1)
        lu_solve(M, piv, b2)
        for j in range(N):
            u[j] -= b1[j]
            v[j] -= b2[j]
        nv = np.sqrt(_dotw(v, v, w2))
        if not np.isfinite(nv) or nv == 0.0:
            return 2, it
        for j in range(N):
            v[j] /= nv
        dnorm = inf_norm(b1)
        if not np.isfinite(dnorm):
            return 2, it
    return 1, max_it


@njit(cache=True)
def _eig_tests(D, n, ev, Ac):
    """Eigenvalues of A = D[:, :n] into ev (Ac: real n x n work array); returns (stability code, hopf test, kappa)."""
    for i in range(n):
        for j in range(n):
            Ac[i, j] = D[i, j]
    eigvals_real(Ac, ev)
    g, kappa = hopf_test(ev)
    return stability_class(ev, default_stability_tol(ev)), g, kappa


@njit(cache=True)
def _n_right_of(ev, level):
    """Number of eigenvalues with Re > level."""
    c = 0
    for i in range(ev.shape[0]):
        if ev[i].real > level:
            c += 1
    return c


@njit(cache=True)
def _crossings_missed(tests, eig, a, b):
    """True when the eigenvalues crossing the imaginary axis between points a and b are more
    than the sign changes of the test functions account for (a real eigenvalue per LP or BP
    change, a pair per Hopf change): e.g. two Hopf pairs in one step leave the Hopf test's sign
    unchanged. The step is then refined. A crossing counts only when an eigenvalue passes the
    whole band |Re| <= tol (numerics.stability's tolerance) between a and b, so that neutral
    eigenvalues and slow crossings inside the band do not refine steps."""
    tol = max(default_stability_tol(eig[a]), default_stability_tol(eig[b]))
    jump = min(abs(_n_right_of(eig[b], tol) - _n_right_of(eig[a], tol)),
               abs(_n_right_of(eig[b], -tol) - _n_right_of(eig[a], -tol)))
    seen = 0
    if tests[a, 0] * tests[b, 0] < 0.0:
        seen += 1
    if tests[a, 1] * tests[b, 1] < 0.0:
        seen += 1
    if tests[a, 2] * tests[b, 2] < 0.0:
        seen += 2
    return jump > seen


@njit(cache=True)
def _detect(tests, a, b, det_lp, det_bp, det_hb, events, n_ev):
    """Record sign changes of the test functions between points a and b; returns new n_ev."""
    cap = events.shape[0]
    bp_change = tests[a, 1] * tests[b, 1] < 0.0
    if det_bp and bp_change and n_ev < cap:
        events[n_ev, 0] = 2
        events[n_ev, 1] = a
        n_ev += 1
    if det_lp and (not bp_change) and tests[a, 0] * tests[b, 0] < 0.0 and n_ev < cap:
        events[n_ev, 0] = 1
        events[n_ev, 1] = a
        n_ev += 1
    if det_hb and tests[a, 2] * tests[b, 2] < 0.0 and n_ev < cap:
        events[n_ev, 0] = 3
        events[n_ev, 1] = a
        n_ev += 1
    return n_ev


@njit(cache=True)
def _store(m, u, t, bp, D, n, pts, tans, eig, stab, tests, evbuf, Ac):
    for j in range(n + 1):
        pts[m, j] = u[j]
        tans[m, j] = t[j]
    code, g, _ = _eig_tests(D, n, evbuf, Ac)
    for i in range(n):
        eig[m, i] = evbuf[i]
    stab[m] = code
    tests[m, 0] = t[n]
    tests[m, 1] = bp
    tests[m, 2] = g
