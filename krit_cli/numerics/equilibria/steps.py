"""Named steps of one pseudo-arclength step on H(u) = 0, u = (x, lambda), each on the records of
:mod:`.common` and the work arrays :class:`EqWork`: H and DH, the unit tangent (Keller 1977), the
Moore-Penrose corrector (Allgower & Georg 2003, sec. 5.2; MATCONT), the eigenvalue test functions,
the check for eigenvalue crossings the tests miss, detection of sign changes, storage of a point."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..core.derivatives import jacobian
from ..core.linalg import eigvals_real, inf_norm, lu_det, lu_factor, lu_solve
from ..core.stability import default_stability_tol, stability_class
from .detect import hopf_test, param_column


class EqWork(NamedTuple):
    """Work arrays of one branch (n states, N = n + 1 unknowns u = (x, lambda)): x, p (a copy of
    the parameters, p[k] = lambda), A = F_x, F(x +- h), D = DH (n, N), the bordered M (N, N) with
    pivots, the residual h = H(u), two N-vectors b1, b2, the eigenvalue buffer and a copy of A."""

    x: np.ndarray
    p: np.ndarray
    A: np.ndarray
    fp: np.ndarray
    fm: np.ndarray
    D: np.ndarray
    M: np.ndarray
    piv: np.ndarray
    h: np.ndarray
    b1: np.ndarray
    b2: np.ndarray
    evbuf: np.ndarray
    Ac: np.ndarray


@njit(cache=True)
def eq_work(n, p0):
    """Allocate an :class:`EqWork` for n states (p a copy of p0)."""
    N = n + 1
    return EqWork(
        np.empty(n), p0.copy(), np.empty((n, n)), np.empty(n), np.empty(n), np.empty((n, N)),
        np.empty((N, N)), np.empty(N, dtype=np.int64), np.empty(n), np.empty(N), np.empty(N),
        np.empty(n, dtype=np.complex128), np.empty((n, n)),
    )  # fmt: skip


@njit(cache=True, inline="always")
def _dotw(a, b, w2):
    """<a, b>_W = a_x . b_x + w2 a_lambda b_lambda (the arclength inner product)."""
    n = a.shape[0] - 1
    s = 0.0
    for i in range(n):
        s += a[i] * b[i]
    return s + w2 * a[n] * b[n]


@njit(cache=True, inline="always")
def _H(prob, u, x, p, h):
    """h = H(u) = F(x, p[k] = lambda) (x, p: work copies)."""
    n = x.shape[0]
    for i in range(n):
        x[i] = u[i]
    p[prob.k] = u[n]
    prob.rhs(x, p, h)


@njit(cache=True, inline="always")
def _DH(prob, u, x, p, A, fp, fm, D):
    """D = DH(u) = [A | F_lambda] (A analytic or central differences, F_lambda central differences;
    x, p, A, fp, fm: work arrays)."""
    n = x.shape[0]
    for i in range(n):
        x[i] = u[i]
    p[prob.k] = u[n]
    jacobian(prob.rhs, prob.jac, prob.has_jac, x, p, A)
    param_column(prob.rhs, x, p, prob.k, fp, fm)
    for i in range(n):
        for j in range(n):
            D[i, j] = A[i, j]
        D[i, n] = fp[i]


@njit(cache=True, inline="always")
def _border(D, M, v, w2):
    """M = [DH; v^T W] from D = DH."""
    n = D.shape[0]
    for i in range(n):
        for j in range(n + 1):
            M[i, j] = D[i, j]
    for j in range(n):
        M[n, j] = v[j]
    M[n, n] = w2 * v[n]


@njit(cache=True, inline="always")
def _tangent(D, M, piv, v, w2, t):
    """Unit tangent t from [DH; v^T W] t = e_{n+1} (so v^T W t > 0), DH in D, M and piv work
    arrays (Keller 1977). Returns (ok, det [DH; t^T W]), the BP test function."""
    n = D.shape[0]
    _border(D, M, v, w2)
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


@njit(cache=True, inline="always")  # inlined: no reference counts on the records per call
def _corrector(prob, u, v, w, w2, tol, max_it):
    """Moore-Penrose corrector from u along the refreshed tangent v (both updated in place):
    with M = [DH(u_i); v_i^T W], u_{i+1} = u_i - M^-1 [H(u_i); 0], v_{i+1} = v_i - M^-1 [DH(u_i) v_i; 0]
    normalised (Allgower & Georg 2003, sec. 5.2). Converged when ||H||_inf <= tol and the update is
    below sqrt(tol) (1 + ||u||) (or ||H|| <= 1e-3 tol).

    Returns (code, iterations): code 0 converged, 1 not converged, 2 non-finite values.
    """
    x, p, A, fp, fm, D, M, piv, h, b1, b2 = w.x, w.p, w.A, w.fp, w.fm, w.D, w.M, w.piv, w.h, w.b1, w.b2
    n = h.shape[0]
    N = n + 1
    dnorm = np.inf
    for it in range(max_it + 1):
        _H(prob, u, x, p, h)
        res = inf_norm(h)
        if not np.isfinite(res):
            return 2, it
        if res <= tol and (dnorm <= np.sqrt(tol) * (1.0 + inf_norm(u)) or res <= 1e-3 * tol):
            return 0, it
        if it == max_it:
            break
        _DH(prob, u, x, p, A, fp, fm, D)
        if not np.all(np.isfinite(D)):  # NaN/inf in the Jacobian: not a singular matrix, a NONFINITE model
            return 2, it
        _border(D, M, v, w2)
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
def _eig_tests(D, Ac, ev):
    """Eigenvalues of A = D[:, :n] into ev (Ac: a real n x n work array); returns (stability code,
    Hopf test, kappa) (test functions of :func:`krit_cli.numerics.equilibria.detect.hopf_test`)."""
    n = D.shape[0]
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


@njit(cache=True, inline="always")  # inlined: no reference counts on the records per call
def _crossings_missed(out, a, b):
    """True when the eigenvalues crossing the imaginary axis between points a and b are more
    than the sign changes of the test functions account for (a real eigenvalue per LP or BP
    change, a pair per Hopf change): e.g. two Hopf pairs in one step leave the Hopf test's sign
    unchanged. The step is then refined. A crossing counts only when an eigenvalue passes the
    whole band |Re| <= tol (numerics.stability's tolerance) between a and b, so that neutral
    eigenvalues and slow crossings inside the band do not refine steps."""
    eig, tests = out.eig, out.tests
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


@njit(cache=True, inline="always")  # inlined: no reference counts on the records per call
def _detect(out, a, b, st, n_ev):
    """Record in out.events the sign changes of the watched test functions between points a and b
    (an LP only when the BP test keeps its sign); returns the new event count."""
    tests, events = out.tests, out.events
    cap = events.shape[0]
    bp_change = tests[a, 1] * tests[b, 1] < 0.0
    if st.detect_bp and bp_change and n_ev < cap:
        events[n_ev, 0] = 2
        events[n_ev, 1] = a
        n_ev += 1
    if st.detect_lp and (not bp_change) and tests[a, 0] * tests[b, 0] < 0.0 and n_ev < cap:
        events[n_ev, 0] = 1
        events[n_ev, 1] = a
        n_ev += 1
    if st.detect_hb and tests[a, 2] * tests[b, 2] < 0.0 and n_ev < cap:
        events[n_ev, 0] = 3
        events[n_ev, 1] = a
        n_ev += 1
    return n_ev


@njit(cache=True, inline="always")  # inlined: no reference counts on the records per call
def _store(m, u, t, bp, w, out):
    """Row m of ``out``: u, t, the eigenvalues of A (from w.D), stability and the test functions
    (LP = t_lambda, BP = det [DH; t^T W] = ``bp``, HB)."""
    pts, tans, eig, tests, ev = out.pts, out.tans, out.eig, out.tests, w.evbuf
    n = ev.shape[0]
    for j in range(n + 1):
        pts[m, j] = u[j]
        tans[m, j] = t[j]
    code, g, _ = _eig_tests(w.D, w.Ac, ev)
    for i in range(n):
        eig[m, i] = ev[i]
    out.stab[m] = code
    tests[m, 0] = t[n]
    tests[m, 1] = bp
    tests[m, 2] = g
