"""Pseudo-arclength continuation of equilibria with detection and location of LP, BP, HB.

Curve H(u) = 0, u = (x, lambda) in R^(n+1), H(u) = F(x, p with p[k] = lambda).

* Predictor: u + ds t along the unit tangent (Keller 1977).
* Corrector: Moore-Penrose Newton (Allgower & Georg, *Introduction to Numerical
  Continuation Methods*, SIAM 2003, sec. 5.2; MATCONT's corrector): with
  M = [DH(u_i); v_i^T W], u_{i+1} = u_i - M^-1 [H(u_i); 0] and the tangent refreshed at each
  iterate, v_{i+1} = v_i - M^-1 [DH(u_i) v_i; 0], normalised. W = diag(1, .., 1, w^2) weighs the
  parameter (settings.param_weight = w) in the arclength norm.
* Step control: x growth after convergence in <= 3 iterations, halve on failure (no
  convergence, jump larger than ds from the prediction, or tangent turning by > 37 deg),
  STEP_TOO_SMALL below ds_min; ends at the parameter window (landing exactly on the end
  value by Newton at fixed parameter), at the state bound, at the point budget, or when
  the branch passes its start point again in the same direction (CLOSED).
* Test functions at every point (MATCONT style): LP = t_lambda (parameter component of the
  unit tangent); BP = det [DH; t^T W] (= det [A F_lambda; v^T]); an LP is reported only if the
  BP test keeps its sign; HB = sign(prod(l_i + l_j)) min|l_i + l_j| (bifurcation.hopf_test),
  neutral saddles rejected (reported as NS). A step across which more eigenvalues cross the
  imaginary axis than these sign changes account for (two Hopf pairs in one step leave the
  HB test's sign unchanged) is halved until they separate.
* Location of each sign change: Illinois regula falsi along the curve (points are
  corrected onto the curve orthogonally to the secant of the bracketing points), then Newton
  on the extended system (bifurcation.extended_newton) to ``locate_tol``.

The whole loop of one branch runs in one numba call (:func:`continue_entry`); each special
point is located by one call of :func:`locate_entry`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

from .bifurcation import (
    extended_newton,
    first_lyapunov,
    hopf_test,
    param_column,
)
from .derivatives import jacobian
from .linalg import eigvals_real, inf_norm, lu_det, lu_factor, lu_solve
from .newton import newton_core
from .results import Branch, BranchStatus, ContinuationSettings, SpecialKind, SpecialPoint
from .signatures import C128_1D, C128_2D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE
from .stability import default_stability_tol, stability_class

I64_2D = types.int64[:, ::1]

# indices into the settings vector passed to numba
S_DS, S_DSMIN, S_DSMAX, S_MAXPTS, S_TOL, S_MAXIT, S_PMIN, S_PMAX = 0, 1, 2, 3, 4, 5, 6, 7
S_BOUND, S_GROW, S_LP, S_BP, S_HB, S_LOCTOL, S_WEIGHT, S_DIR = 8, 9, 10, 11, 12, 13, 14, 15
N_SETTINGS = 16

# notes returned by the core (why RANGE etc.)
NOTE_NONE = 0
NOTE_LANDED = 1  # landed exactly on the window end
NOTE_LANDING_FAILED = 2  # crossed the window end, Newton at the end value failed
NOTE_STATE_BOUND = 3
NOTE_START_OUTSIDE = 4
NOTE_START_SINGULAR = 5  # tangent at the start undefined (singular bordered matrix)

COS_MAX_TURN = 0.8  # reject steps whose tangent turns by more than acos(0.8) ~ 37 deg


def settings_vector(s: ContinuationSettings) -> np.ndarray:
    v = np.empty(N_SETTINGS)
    v[S_DS] = s.ds
    v[S_DSMIN] = s.ds_min
    v[S_DSMAX] = s.ds_max
    v[S_MAXPTS] = s.max_points
    v[S_TOL] = s.newton_tol
    v[S_MAXIT] = s.max_newton_iter
    v[S_PMIN] = s.param_min
    v[S_PMAX] = s.param_max
    v[S_BOUND] = s.state_bound
    v[S_GROW] = s.step_growth
    v[S_LP] = 1.0 if s.detect_lp else 0.0
    v[S_BP] = 1.0 if s.detect_bp else 0.0
    v[S_HB] = 1.0 if s.detect_hopf else 0.0
    v[S_LOCTOL] = s.locate_tol
    v[S_WEIGHT] = s.param_weight
    v[S_DIR] = 1.0 if s.direction >= 0 else -1.0
    return v


# ------------------------------------------------------------------ numba helpers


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


@njit(cache=True)
def continue_core(rhs, jac, has_jac, x0, p0, k, tangent0, st, pts, tans, eig, stab, tests, events):
    """One branch of pseudo-arclength continuation (see module docstring).

    Returns (n_points, n_events, status, corrector_failures, note).
    """
    n = x0.shape[0]
    N = n + 1
    ds = st[S_DS]
    ds_min = st[S_DSMIN]
    ds_max = st[S_DSMAX]
    max_pts = min(int(st[S_MAXPTS]), pts.shape[0])
    tol = st[S_TOL]
    max_it = int(st[S_MAXIT])
    pmin = st[S_PMIN]
    pmax = st[S_PMAX]
    bound = st[S_BOUND]
    grow = st[S_GROW]
    det_lp = st[S_LP] != 0.0
    det_bp = st[S_BP] != 0.0
    det_hb = st[S_HB] != 0.0
    w2 = st[S_WEIGHT] ** 2
    direction = st[S_DIR]

    p = p0.copy()
    x = np.empty(n)
    A = np.empty((n, n))
    fp = np.empty(n)
    fm = np.empty(n)
    D = np.empty((n, N))
    M = np.empty((N, N))
    piv = np.empty(N, dtype=np.int64)
    h = np.empty(n)
    b1 = np.empty(N)
    b2 = np.empty(N)
    evbuf = np.empty(n, dtype=np.complex128)
    Ac = np.empty((n, n))
    u = np.empty(N)
    t = np.empty(N)
    v = np.empty(N)
    un = np.empty(N)
    tn = np.empty(N)

    for i in range(n):
        u[i] = x0[i]
    u[n] = p0[k]
    tnorm = 0.0
    for j in range(N):
        tnorm += tangent0[j] ** 2
    if tnorm > 0.0:
        for j in range(N):
            v[j] = tangent0[j]
        nv = np.sqrt(_dotw(v, v, w2))
        for j in range(N):
            v[j] /= nv
        code, _ = _corrector(rhs, jac, has_jac, u, v, n, k, x, p, w2, tol, max(max_it, 20), A, fp, fm, D, M, piv, h, b1, b2)
        if code != 0:
            return 0, 0, 4, 0, NOTE_NONE
    else:
        xs = x0.copy()
        p[k] = u[n]
        conv, _, _ = newton_core(rhs, jac, has_jac, xs, p, tol, 50)
        if not conv:
            return 0, 0, 4, 0, NOTE_NONE
        for i in range(n):
            u[i] = xs[i]
        for j in range(N):
            v[j] = 0.0
        v[n] = direction / np.sqrt(w2)
    _DH(rhs, jac, has_jac, u, n, k, x, p, A, fp, fm, D)
    ok, bp = _tangent(D, v, w2, t, M, piv)
    if not ok:
        return 0, 0, 4, 0, NOTE_START_SINGULAR
    _store(0, u, t, bp, D, n, pts, tans, eig, stab, tests, evbuf, Ac)
    m = 1
    n_ev = 0
    fails = 0
    if u[n] < pmin or u[n] > pmax:
        return m, n_ev, 0, fails, NOTE_START_OUTSIDE

    u0 = u.copy()
    t0 = t.copy()
    far = False
    last_nonfinite = False
    status = 1
    note = NOTE_NONE
    while True:
        if m >= max_pts:
            status = 1
            break
        for j in range(N):
            un[j] = u[j] + ds * t[j]
            v[j] = t[j]
        code, iters = _corrector(rhs, jac, has_jac, un, v, n, k, x, p, w2, tol, max_it, A, fp, fm, D, M, piv, h, b1, b2)
        good = code == 0
        if good:
            dev = 0.0
            for j in range(N):
                b1[j] = un[j] - (u[j] + ds * t[j])
            dev = np.sqrt(_dotw(b1, b1, w2))
            good = dev <= ds
        if good:
            _DH(rhs, jac, has_jac, un, n, k, x, p, A, fp, fm, D)
            if not np.all(np.isfinite(D)):
                code = 2
                good = False
            else:
                okt, bpn = _tangent(D, v, w2, tn, M, piv)
                good = okt and _dotw(tn, t, w2) >= COS_MAX_TURN
        if not good:
            fails += 1
            last_nonfinite = last_nonfinite or code == 2  # any non-finite attempt since the last accepted step
            ds *= 0.5
            if ds < ds_min:
                status = 5 if last_nonfinite else 3
                break
            continue
        last_nonfinite = False
        # state bound
        if inf_norm(un[:n]) > bound:
            status = 0
            note = NOTE_STATE_BOUND
            break
        lam = un[n]
        if lam > pmax or lam < pmin:
            endv = pmax if lam > pmax else pmin
            status = 0
            note = NOTE_LANDING_FAILED
            if abs(endv - u[n]) <= 1e-14 * (1.0 + abs(endv)):
                note = NOTE_LANDED
                break
            s = (endv - u[n]) / (lam - u[n])
            xg = np.empty(n)
            for i in range(n):
                xg[i] = u[i] + s * (un[i] - u[i])
            p[k] = endv
            conv, _, _ = newton_core(rhs, jac, has_jac, xg, p, tol, 20)
            if conv:
                for i in range(n):
                    b1[i] = xg[i] - u[i]
                b1[n] = endv - u[n]
                if np.sqrt(_dotw(b1, b1, w2)) <= 2.0 * ds:
                    for i in range(n):
                        un[i] = xg[i]
                    un[n] = endv
                    _DH(rhs, jac, has_jac, un, n, k, x, p, A, fp, fm, D)
                    okt, bpn = _tangent(D, tn, w2, b2, M, piv)
                    if okt:
                        for j in range(N):
                            tn[j] = b2[j]
                        _store(m, un, tn, bpn, D, n, pts, tans, eig, stab, tests, evbuf, Ac)
                        n_ev = _detect(tests, m - 1, m, det_lp, det_bp, det_hb, events, n_ev)
                        m += 1
                        note = NOTE_LANDED
            break
        # closure: does the segment u -> un pass the start point (same direction)?
        seglen2 = 0.0
        for j in range(N):
            b1[j] = un[j] - u[j]
        seglen2 = _dotw(b1, b1, w2)
        if far and _dotw(tn, t0, w2) > 0.0:
            for j in range(N):
                b2[j] = u0[j] - u[j]
            tau = _dotw(b2, b1, w2) / seglen2
            tau = min(1.0, max(0.0, tau))
            for j in range(N):
                b2[j] = u[j] + tau * b1[j] - u0[j]
            dmin = np.sqrt(_dotw(b2, b2, w2))
            if dmin <= 0.1 * np.sqrt(seglen2) + 1e3 * tol:
                for j in range(N):
                    pts[m, j] = pts[0, j]
                    tans[m, j] = tans[0, j]
                for i in range(n):
                    eig[m, i] = eig[0, i]
                stab[m] = stab[0]
                for j in range(3):
                    tests[m, j] = tests[0, j]
                n_ev = _detect(tests, m - 1, m, det_lp, det_bp, det_hb, events, n_ev)
                m += 1
                status = 2
                break
        _store(m, un, tn, bpn, D, n, pts, tans, eig, stab, tests, evbuf, Ac)
        if (det_lp or det_bp or det_hb) and ds > 4.0 * ds_min and _crossings_missed(tests, eig, m - 1, m):
            ds *= 0.5  # two events inside one step: shorten it (the stored row is overwritten)
            continue
        n_ev = _detect(tests, m - 1, m, det_lp, det_bp, det_hb, events, n_ev)
        m += 1
        for j in range(N):
            u[j] = un[j]
            t[j] = tn[j]
            b2[j] = u[j] - u0[j]
        if not far and np.sqrt(_dotw(b2, b2, w2)) > 3.0 * np.sqrt(seglen2):
            far = True
        if iters <= 3:
            ds = min(ds * grow, ds_max)
    return m, n_ev, status, fails, note


@njit(
    types.UniTuple(types.int64, 5)(
        RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, types.int64, F64_1D, F64_1D,
        F64_2D, F64_2D, C128_2D, I64_1D, F64_2D, I64_2D,
    ),
    cache=True,
)
def continue_entry(rhs, jac, has_jac, x0, p0, k, tangent0, st, pts, tans, eig, stab, tests, events):
    """Python-callable :func:`continue_core` (explicit signature, cached)."""
    return continue_core(rhs, jac, has_jac, x0, p0, k, tangent0, st, pts, tans, eig, stab, tests, events)


# ------------------------------------------------------------------ location


@njit(cache=True)
def _curve_test(kind, rhs, jac, has_jac, s, ua, ub, sec, n, k, p, w2, tol, max_it, u, t):
    """Point u(s) on the curve near ua + s (ub - ua) (corrected orthogonally to ``sec``), its tangent t
    and the test function of ``kind`` there. Returns (ok, value, kappa)."""
    N = n + 1
    x = np.empty(n)
    A = np.empty((n, n))
    fp = np.empty(n)
    fm = np.empty(n)
    D = np.empty((n, N))
    M = np.empty((N, N))
    piv = np.empty(N, dtype=np.int64)
    h = np.empty(n)
    b1 = np.empty(N)
    b2 = np.empty(N)
    v = sec.copy()
    for j in range(N):
        u[j] = ua[j] + s * (ub[j] - ua[j])
    code, _ = _corrector(rhs, jac, has_jac, u, v, n, k, x, p, w2, tol, max_it, A, fp, fm, D, M, piv, h, b1, b2)
    if code != 0:
        return False, 0.0, 0.0
    _DH(rhs, jac, has_jac, u, n, k, x, p, A, fp, fm, D)
    ok, bp = _tangent(D, sec, w2, t, M, piv)
    if not ok:
        return False, 0.0, 0.0
    if kind == 1:
        return True, t[n], 0.0
    if kind == 2:
        return True, bp, 0.0
    ev = np.empty(n, dtype=np.complex128)
    Ac = np.empty((n, n))
    _, g, kappa = _eig_tests(D, n, ev, Ac)
    return True, g, kappa


@njit(cache=True)
def locate_core(rhs, jac, has_jac, kind, ua, ub, p0, k, st, out_u, out_t, out_q, info):
    """Locate a zero of test function ``kind`` (1 LP, 2 BP, 3 HB) between curve points ua, ub.

    Stage 1: Illinois regula falsi on s in [0, 1]. Stage 2: Newton on the extended system.
    info: [located, test value, residual ||F||, omega, kind found (3 HB / 4 NS), stage-1
    iterations, stage-2 iterations, stage-1 parameter, stage-2 converged].
    """
    n = ua.shape[0] - 1
    N = n + 1
    tol = st[S_TOL]
    loc_tol = st[S_LOCTOL]
    w2 = st[S_WEIGHT] ** 2
    max_it = max(int(st[S_MAXIT]), 10)
    p = p0.copy()
    sec = np.empty(N)
    for j in range(N):
        sec[j] = ub[j] - ua[j]
    ns = np.sqrt(_dotw(sec, sec, w2))
    for j in range(N):
        sec[j] /= ns
    u = np.empty(N)
    t = np.empty(N)
    for j in range(9):
        info[j] = 0.0
    ok_a, ga, _ = _curve_test(kind, rhs, jac, has_jac, 0.0, ua, ub, sec, n, k, p, w2, tol, max_it, u, t)
    ok_b, gb, _ = _curve_test(kind, rhs, jac, has_jac, 1.0, ua, ub, sec, n, k, p, w2, tol, max_it, u, t)
    if not (ok_a and ok_b) or ga * gb > 0.0:
        for j in range(N):
            out_u[j] = ua[j]
            out_t[j] = t[j]
        info[1] = ga
        return
    lo, glo, hi, ghi = 0.0, ga, 1.0, gb
    side = 0
    s = 0.5
    lam_prev = np.inf
    lam = ua[n]
    g = ga
    kappa = 0.0
    it1 = 0
    sec_conv = False
    for it in range(100):
        it1 = it + 1
        s = (lo * ghi - hi * glo) / (ghi - glo)
        if not (lo < s < hi):
            s = 0.5 * (lo + hi)
        ok, g, kappa = _curve_test(kind, rhs, jac, has_jac, s, ua, ub, sec, n, k, p, w2, tol, max_it, u, t)
        if not ok:
            break
        lam = u[n]
        if g == 0.0 or abs(lam - lam_prev) <= 0.01 * loc_tol * max(1.0, abs(lam)) or hi - lo < 1e-15:
            sec_conv = True
            break
        lam_prev = lam
        if g * ghi > 0.0:
            hi, ghi = s, g
            if side == 1:
                glo *= 0.5
            side = 1
        else:
            lo, glo = s, g
            if side == -1:
                ghi *= 0.5
            side = -1
    for j in range(N):
        out_u[j] = u[j]
        out_t[j] = t[j]
    info[5] = it1
    info[7] = lam
    kind_found = kind
    # stage 2: extended system
    A = np.empty((n, n))
    x = u[:n].copy()
    p[k] = u[n]
    jacobian(rhs, jac, has_jac, x, p, A)
    conv2 = False
    it2 = 0
    if kind == 1:
        z = np.empty(2 * n + 1)
        cr = np.empty(n)
        nv = 0.0
        for i in range(n):
            nv += t[i] * t[i]
        for i in range(n):
            cr[i] = t[i] / nv
        for j in range(N):
            z[j] = u[j]
        for i in range(n):
            z[N + i] = t[i]
        conv2, _, it2 = extended_newton(1, rhs, jac, has_jac, z, n, k, p0, cr, cr, loc_tol, 30)
    elif kind == 2:
        # left null vector psi of DH: first n entries of the left null vector of [DH; t^T W]
        D = np.empty((n, N))
        fp = np.empty(n)
        fm = np.empty(n)
        _DH(rhs, jac, has_jac, u, n, k, x, p, A, fp, fm, D)
        MT = np.empty((N, N))
        for i in range(n):
            for j in range(N):
                MT[j, i] = D[i, j]
        for j in range(N):
            MT[j, n] = t[j] * (w2 if j == n else 1.0)
        piv = np.empty(N, dtype=np.int64)
        y = np.ones(N)
        if lu_factor(MT, piv) != 0:
            for _ in range(2):
                lu_solve(MT, piv, y)
                ny = np.sqrt(np.sum(y * y))
                y /= ny
        z = np.empty(2 * n + 2)
        for j in range(N):
            z[j] = u[j]
        z[N] = 0.0
        ny = np.sqrt(np.sum(y[:n] * y[:n]))
        for i in range(n):
            z[N + 1 + i] = y[i] / ny
        dummy = np.empty(n)
        conv2, _, it2 = extended_newton(2, rhs, jac, has_jac, z, n, k, p0, dummy, dummy, loc_tol, 30)
    else:
        if kappa <= 0.0:
            kind_found = 4
        else:
            Ac = np.empty((n, n), dtype=np.complex128)
            for i in range(n):
                for j in range(n):
                    Ac[i, j] = A[i, j] + 0.0j
            w, V = np.linalg.eig(Ac)
            om = np.sqrt(kappa)
            best = 0
            bd = np.inf
            for i in range(n):
                d = abs(w[i] - 1j * om)
                if d < bd:
                    bd = d
                    best = i
            q = V[:, best].copy()
            nq = np.sqrt(np.sum(np.abs(q) ** 2))
            q /= nq
            cr = q.real.copy()
            ci = q.imag.copy()
            z = np.empty(3 * n + 2)
            for j in range(N):
                z[j] = u[j]
            z[N] = w[best].imag
            for i in range(n):
                z[N + 1 + i] = cr[i]
                z[2 * n + 2 + i] = ci[i]
            conv2, _, it2 = extended_newton(3, rhs, jac, has_jac, z, n, k, p0, cr, ci, loc_tol, 30)
            if conv2 and z[N] != 0.0:
                info[3] = abs(z[N])
                for i in range(n):
                    out_q[i] = z[N + 1 + i] + 1j * z[2 * n + 2 + i]
                if z[N] < 0.0:
                    for i in range(n):
                        out_q[i] = np.conj(out_q[i])
            else:
                conv2 = False
                info[3] = om
                for i in range(n):
                    out_q[i] = q[i]
    if conv2:
        # accept only if the refined point stays within the bracket's reach
        zu = z[:N].copy()
        for j in range(N):
            sec[j] = zu[j] - out_u[j]
        span = np.sqrt(_dotw(ub - ua, ub - ua, w2))
        if np.sqrt(_dotw(sec, sec, w2)) <= span + 1e-8 and np.isfinite(zu[n]):
            for j in range(N):
                out_u[j] = zu[j]
        else:
            conv2 = False
    info[6] = it2
    info[8] = 1.0 if conv2 else 0.0
    # test value and residual at the final point
    for j in range(N):
        sec[j] = ub[j] - ua[j]
    ns = np.sqrt(_dotw(sec, sec, w2))
    for j in range(N):
        sec[j] /= ns
    x = out_u[:n].copy()
    p[k] = out_u[n]
    f = np.empty(n)
    rhs(x, p, f)
    info[2] = inf_norm(f)
    D = np.empty((n, N))
    fp = np.empty(n)
    fm = np.empty(n)
    _DH(rhs, jac, has_jac, out_u, n, k, x, p, A, fp, fm, D)
    M = np.empty((N, N))
    piv = np.empty(N, dtype=np.int64)
    if kind == 2:
        # tangent at a branch point is not unique: keep the stage-1 tangent, test = det [DH; t^T W]
        for i in range(n):
            for j in range(N):
                M[i, j] = D[i, j]
        for j in range(N):
            M[n, j] = out_t[j] * (w2 if j == n else 1.0)
        info[1] = lu_det(M, lu_factor(M, piv))
    else:
        ok, bpv = _tangent(D, sec, w2, t, M, piv)
        if ok:
            for j in range(N):
                out_t[j] = t[j]
        if kind == 1:
            info[1] = out_t[n]
        else:
            ev = np.empty(n, dtype=np.complex128)
            Ac2 = np.empty((n, n))
            _, g, _ = _eig_tests(D, n, ev, Ac2)
            info[1] = g
    info[4] = kind_found
    info[0] = 1.0 if (conv2 or sec_conv) and info[2] <= max(10.0 * tol, 1e-8) else 0.0


@njit(
    types.void(
        RHS_TYPE, JAC_TYPE, types.boolean, types.int64, F64_1D, F64_1D, F64_1D, types.int64, F64_1D,
        F64_1D, F64_1D, C128_1D, F64_1D,
    ),
    cache=True,
)
def locate_entry(rhs, jac, has_jac, kind, ua, ub, p0, k, st, out_u, out_t, out_q, info):
    """Python-callable :func:`locate_core` (explicit signature, cached)."""
    locate_core(rhs, jac, has_jac, kind, ua, ub, p0, k, st, out_u, out_t, out_q, info)


@njit(
    types.void(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, types.int64, F64_2D),
    cache=True,
)
def augmented_jacobian_entry(rhs, jac, has_jac, u, p0, k, D):
    """D = [A | F_lambda] at u = (x, lambda) (Python-callable, cached)."""
    n = u.shape[0] - 1
    p = p0.copy()
    x = np.empty(n)
    A = np.empty((n, n))
    fp = np.empty(n)
    fm = np.empty(n)
    _DH(rhs, jac, has_jac, u, n, k, x, p, A, fp, fm, D)


# ------------------------------------------------------------------ Python API

_KIND = {1: SpecialKind.LP, 2: SpecialKind.BP, 3: SpecialKind.HB, 4: SpecialKind.NS}


def _fx(funcs, x, p):
    from .derivatives import jacobian_entry

    n = len(x)
    J = np.empty((n, n))
    jacobian_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), np.ascontiguousarray(x, dtype=np.float64),
                   np.ascontiguousarray(p, dtype=np.float64), J)
    return J


def _message(status: BranchStatus, note: int, m: int, pmin: float, pmax: float, fails: int, ds_min: float) -> str:
    if status == BranchStatus.START_FAILED:
        if note == NOTE_START_SINGULAR:
            return "start point converged but its tangent is undefined (singular augmented Jacobian)"
        return "Newton did not converge at the start point"
    if status == BranchStatus.RANGE:
        if note == NOTE_STATE_BOUND:
            return f"state left the bound after {m} points"
        if note == NOTE_START_OUTSIDE:
            return "start point outside the parameter window"
        if note == NOTE_LANDED:
            return f"reached the parameter window end after {m} points"
        return f"crossed the parameter window end after {m} points (landing on the end value failed)"
    if status == BranchStatus.MAX_POINTS:
        return f"point budget of {m} used up"
    if status == BranchStatus.CLOSED:
        return f"branch closed on itself after {m} points"
    if status == BranchStatus.STEP_TOO_SMALL:
        return f"corrector failed with step below ds_min = {ds_min:g} after {m} points ({fails} failures)"
    if status == BranchStatus.NONFINITE:
        return f"non-finite right-hand side after {m} points"
    return ""


def locate_special(funcs, kind: int, ua, ub, p, param_index, settings: ContinuationSettings, *,
                   branch_id: int = 0, index: int = 0) -> SpecialPoint:
    """Locate one special point of ``kind`` (1 LP, 2 BP, 3 HB) between branch points ua, ub."""
    ua = np.ascontiguousarray(ua, dtype=np.float64)
    ub = np.ascontiguousarray(ub, dtype=np.float64)
    pp = np.ascontiguousarray(p, dtype=np.float64)
    N = ua.shape[0]
    n = N - 1
    out_u = np.empty(N)
    out_t = np.empty(N)
    out_q = np.zeros(n, dtype=np.complex128)
    info = np.zeros(9)
    locate_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), int(kind), ua, ub, pp, int(param_index),
                 settings_vector(settings), out_u, out_t, out_q, info)
    kf = _KIND[int(info[4])] if int(info[4]) in _KIND else _KIND[int(kind)]
    x = out_u[:n].copy()
    pl = pp.copy()
    pl[param_index] = out_u[n]
    A = _fx(funcs, x, pl)
    ev = np.linalg.eigvals(A).astype(np.complex128)
    sp = SpecialPoint(
        kind=kf, branch_id=branch_id, index=index, x=x, param=float(out_u[n]), residual=float(info[2]),
        test_value=float(info[1]), located=bool(info[0]), eigenvalues=ev, tangent=out_t.copy(),
    )
    sp.extra = {"secant_iterations": int(info[5]), "newton_iterations": int(info[6]),
                "secant_param": float(info[7]), "extended_newton_converged": bool(info[8])}
    if kf == SpecialKind.HB:
        omega = float(info[3])
        q = out_q.copy()
        wl, Vl = np.linalg.eig(A.T)
        j = int(np.argmin(np.abs(wl + 1j * omega)))
        padj = Vl[:, j].astype(np.complex128)
        sp.omega = omega
        sp.eigvec = q / np.linalg.norm(q)
        sp.l1 = first_lyapunov(funcs, x, pl, omega, q, padj)
    return sp


def continue_equilibrium(funcs, x0, p, param_index, settings: ContinuationSettings, *, branch_id=0,
                         tangent=None, param_name="") -> Branch:
    """Continue the equilibrium branch through (x0, p[param_index]) in the parameter ``param_index``.

    Without ``tangent`` the start is corrected by Newton at fixed parameter and the branch
    leaves in the direction ``settings.direction`` of the parameter; with ``tangent`` ((n+1,)
    direction in (x, lambda)) the start is corrected by the Moore-Penrose corrector and the
    branch follows that direction (a start whose bordered matrix [DH; t^T] is singular, e.g.
    exactly on a branch point, is moved ds along ``tangent`` and retried). Special points are
    located after the loop. Extra attributes on the returned Branch: ``tangents`` (m, n+1) and
    ``test_values`` (m, 3) = (LP, BP, HB) test functions at each point.
    """
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    pp = np.ascontiguousarray(p, dtype=np.float64)
    n = x0.shape[0]
    N = n + 1
    cap = int(settings.max_points) + 2
    pts = np.zeros((cap, N))
    tans = np.zeros((cap, N))
    eig = np.zeros((cap, n), dtype=np.complex128)
    stab = np.zeros(cap, dtype=np.int64)
    tests = np.zeros((cap, 3))
    events = np.zeros((3 * cap, 2), dtype=np.int64)
    t0 = np.zeros(N) if tangent is None else np.ascontiguousarray(tangent, dtype=np.float64)
    st = settings_vector(settings)
    m, n_ev, status, fails, note = continue_entry(
        funcs.rhs, funcs.jac, bool(funcs.has_jac), x0, pp, int(param_index), t0, st,
        pts, tans, eig, stab, tests, events,
    )
    if status == BranchStatus.START_FAILED and note == NOTE_START_SINGULAR and tangent is not None:
        # e.g. started exactly on a branch point: [DH; t^T] is singular there; start ds further on
        t_unit = t0 / np.linalg.norm(t0)
        u1 = np.concatenate([x0, [pp[param_index]]]) + settings.ds * t_unit
        p1 = pp.copy()
        p1[param_index] = u1[n]
        br = continue_equilibrium(funcs, u1[:n], p1, param_index, settings, branch_id=branch_id,
                                  tangent=t_unit, param_name=param_name)
        br.message = (br.message + "; " if br.message else "") + "started ds along the tangent (singular start point)"
        return br
    status = BranchStatus(int(status))
    br = Branch(
        id=branch_id, param_name=param_name, points=pts[:m].copy(), eigenvalues=eig[:m].copy(),
        stability=stab[:m].copy(), status=status,
        message=_message(status, note, m, settings.param_min, settings.param_max, fails, settings.ds_min),
        newton_failures=int(fails),
    )
    br.tangents = tans[:m].copy()  # extra attribute: unit tangents (n+1) at each point
    br.test_values = tests[:m].copy()  # extra attribute: (LP, BP, HB) test functions
    for e in range(n_ev):
        kind, a = int(events[e, 0]), int(events[e, 1])
        sp = locate_special(funcs, kind, pts[a], pts[a + 1], pp, param_index, settings,
                            branch_id=branch_id, index=a)
        br.special.append(sp)
    br.special.sort(key=lambda s: (s.index, s.param))
    return br


def _second_diff(funcs, u, p, k, a, b):
    """D^2 H(u)[a, b] by central differences of H, step eps^(1/4) max(1, |u|)."""
    n = len(u) - 1
    h = np.finfo(float).eps ** 0.25 * max(1.0, float(np.max(np.abs(u))))

    def H(w):
        pl = np.array(p, dtype=np.float64)
        pl[k] = w[n]
        out = np.empty(n)
        funcs.rhs(np.ascontiguousarray(w[:n]), pl, out)
        return out

    return (H(u + h * a + h * b) - H(u + h * a - h * b) - H(u - h * a + h * b) + H(u - h * a - h * b)) / (4 * h * h)


def branch_directions(funcs, bp: SpecialPoint, p, param_index) -> list[np.ndarray]:
    """Start data of the branch crossing the current one at the branch point ``bp``.

    The null space of DH = [A F_lambda] at the BP is spanned by phi1, phi2 (SVD); with the left
    null vector psi the algebraic branching equation c11 a^2 + 2 c12 a b + c22 b^2 = 0,
    c_ij = psi^T D^2H[phi_i, phi_j] (Keller 1977; Kuznetsov 3rd ed. sec. 10.3.2) gives the two
    branch tangents; the one least parallel to ``bp.tangent`` is the new branch. Returns
    [array([u, t]), array([u, -t])] (each (2, n+1)), or [] if the point is not a simple BP.
    """
    n = len(bp.x)
    u = np.concatenate([bp.x, [bp.param]])
    pp = np.ascontiguousarray(p, dtype=np.float64).copy()
    pp[param_index] = bp.param
    D = np.empty((n, n + 1))
    augmented_jacobian_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), u, pp, int(param_index), D)
    U, S, Vt = np.linalg.svd(D)
    phi1, phi2 = Vt[-1], Vt[-2]
    psi = U[:, -1]
    c11 = psi @ _second_diff(funcs, u, pp, param_index, phi1, phi1)
    c12 = psi @ _second_diff(funcs, u, pp, param_index, phi1, phi2)
    c22 = psi @ _second_diff(funcs, u, pp, param_index, phi2, phi2)
    # directions (cos th, sin th): c11 cos^2 + 2 c12 cos sin + c22 sin^2 = 0, i.e.
    # (c11 + c22)/2 + R cos(2 th - phi) = 0 with R cos(phi) = (c11 - c22)/2, R sin(phi) = c12
    half_sum = 0.5 * (c11 + c22)
    R = np.hypot(0.5 * (c11 - c22), c12)
    if R == 0.0 or abs(half_sum) > R:
        return []
    phi = np.arctan2(c12, 0.5 * (c11 - c22))
    dth = np.arccos(-half_sum / R)
    cands = []
    for th in (0.5 * (phi + dth), 0.5 * (phi - dth)):
        cands.append(np.cos(th) * phi1 + np.sin(th) * phi2)
    cands = [c / np.linalg.norm(c) for c in cands]
    if bp.tangent is not None:
        t_cur = bp.tangent / np.linalg.norm(bp.tangent)
        t_new = min(cands, key=lambda c: abs(c @ t_cur))
    else:
        t_new = cands[0]
    return [np.vstack([u, t_new]), np.vstack([u, -t_new])]


def _polyline_distance(u, P) -> float:
    """Distance from u to the polyline through the rows of P."""
    if P.shape[0] == 1:
        return float(np.linalg.norm(P[0] - u))
    a = P[:-1]
    d = P[1:] - a
    L2 = np.einsum("ij,ij->i", d, d)
    L2[L2 == 0] = 1.0
    tau = np.clip(np.einsum("ij,ij->i", u - a, d) / L2, 0.0, 1.0)
    c = a + tau[:, None] * d
    return float(np.min(np.linalg.norm(c - u, axis=1)))


def _dist_to_branch(u, br: Branch) -> float:
    return _polyline_distance(u, br.points)


def _segment_distance(u, a, b) -> float:
    """Distance from u to the segment [a, b]."""
    d = b - a
    L2 = float(d @ d)
    t = 0.0 if L2 == 0.0 else min(1.0, max(0.0, float((u - a) @ d) / L2))
    return float(np.linalg.norm(a + t * d - u))


def _stop_at_known_bp(br: Branch, known: list, queue: list, ds: float, funcs, p, param_index) -> None:
    """Cut a switched branch where it reaches a branch point already switched at, when its
    remainder leaves along one of the directions queued there (that remainder is then computed
    once, as the branch switched at that point); the queued direction it arrived along is
    dropped from ``queue``. Status JOINED.

    The arrival is found geometrically (a step passing within ds/2 of the point), not through
    the BP detection on this branch: at a pitchfork the switched branch turns sharply (it has a
    fold there too), and its own BP location can fail. ``known``: [(u_BP, [(u, tangent), ...],
    branch id)].
    """
    P = br.points
    m = P.shape[0]
    far = np.nonzero(np.linalg.norm(P - P[0], axis=1) > 3.0 * ds)[0]
    if m < 3 or far.size == 0:
        return
    for i in range(int(far[0]), m - 1):
        for u_bp, dirs, found_on in known:
            if _segment_distance(u_bp, P[i], P[i + 1]) > 0.5 * ds:
                continue
            head = np.vstack([P[: i + 1], u_bp])
            tail = np.vstack([u_bp, P[i + 1:]])
            starts = [u + ds * t for u, t in dirs]
            if not any(_polyline_distance(s, tail) < ds for s in starts):
                continue
            pl = np.array(p, dtype=np.float64)
            pl[param_index] = u_bp[-1]
            ev = np.linalg.eigvals(_fx(funcs, u_bp[:-1], pl)).astype(np.complex128)
            br.points = head
            br.eigenvalues = np.vstack([br.eigenvalues[: i + 1], ev])
            br.stability = np.concatenate([br.stability[: i + 1], [int(stability_class(ev, default_stability_tol(ev)))]])
            br.tangents = np.vstack([br.tangents[: i + 1], br.tangents[i : i + 1]])
            br.test_values = np.vstack([br.test_values[: i + 1], br.test_values[i : i + 1]])
            br.special = [q for q in br.special if q.index < i or (q.index == i and
                          np.linalg.norm(np.append(q.x, q.param) - P[i]) <= np.linalg.norm(u_bp - P[i]))]
            br.status = BranchStatus.JOINED
            br.message = (f"ends at a branch point already switched at on branch {found_on}: its continuation "
                          "beyond is the branch switched there")
            covered = [j for j, s in enumerate(starts) if _polyline_distance(s, head) < ds]
            for j in covered:
                u, t = dirs[j]
                queue[:] = [q for q in queue if not (q[0] is u and q[1] is t)]
            return


def continue_with_branch_switching(funcs, starts: list[np.ndarray], p, param_index, settings: ContinuationSettings,
                                   *, max_branches=20, both_directions=True, param_name="",
                                   notes: list | None = None, on_branch=None) -> list[Branch]:
    """Continue every start, switch at every BP found, and continue the new branches.

    A start is an (n+1,) array u = (x, lambda) (continued with ``settings.direction`` and, if
    ``both_directions``, the opposite one) or a (2, n+1) array [u; tangent] (continued along
    +tangent and, if ``both_directions``, -tangent). Each direction is its own Branch. At a
    branch point the new branch leaves from u_BP + ds t2 (t2 from :func:`branch_directions`,
    corrected onto the curve) in both directions; the BP itself is prepended as the first
    point. Directions starting on an already computed branch (tested on the predictor, then on
    the first corrected points of a short probe) and BPs already switched at
    are skipped; a switched branch that reaches a branch point already switched at stops there
    (JOINED) when its remainder is one of the directions queued at that point, so a loop of
    branches between two branch points is traced once; at most ``max_branches`` branches are
    computed. Branch.parent / origin are set.
    If the budget stops the work with starts still pending, a sentence saying so is appended
    to ``notes`` (when given). ``on_branch(done, pending)`` is called after every branch.
    """
    from dataclasses import replace

    pp = np.ascontiguousarray(p, dtype=np.float64)
    branches: list[Branch] = []
    queue: list[tuple] = []  # (u, tangent or None, direction, parent, origin, bp or None)
    for s in starts:
        s = np.asarray(s, dtype=np.float64)
        if s.ndim == 1:
            dirs = [settings.direction, -settings.direction] if both_directions else [settings.direction]
            for d in dirs:
                queue.append((s, None, 1 if d >= 0 else -1, None, "start", None))
        else:
            signs = [1.0, -1.0] if both_directions else [1.0]
            for sg in signs:
                queue.append((s[0], sg * s[1], settings.direction, None, "start", None))
    seen_bps: list[np.ndarray] = []
    known: list = []  # (u_BP, its directions, branch id): where a switched branch stops (JOINED)
    while queue and len(branches) < max_branches:
        u, tan, d, parent, origin, bp = queue.pop(0)
        n = len(u) - 1
        if bp is not None:
            u_start = u + settings.ds * tan
            if any(_dist_to_branch(u_start, b) < 0.25 * settings.ds for b in branches):
                continue
        else:
            u_start = u
        pl = pp.copy()
        pl[param_index] = u_start[n]
        st = replace(settings, direction=d)
        if bp is not None and branches:
            # a few steps first: a start that is on a computed branch once corrected is a duplicate
            # (the predictor test above misses it where the branch turns sharply, e.g. at a pitchfork)
            probe = continue_equilibrium(funcs, u_start[:n], pl, param_index, replace(st, max_points=8),
                                         branch_id=len(branches), tangent=tan, param_name=param_name)
            if probe.n_points > 1 and any(
                max(_dist_to_branch(v, b) for v in probe.points[1:]) < 0.25 * settings.ds for b in branches
            ):
                continue
        br = continue_equilibrium(funcs, u_start[:n], pl, param_index, st, branch_id=len(branches),
                                  tangent=tan, param_name=param_name)
        br.parent = parent
        br.origin = origin
        if bp is not None and br.n_points > 0:
            # prepend the branch point itself
            A = _fx(funcs, bp.x, np.where(np.arange(len(pp)) == param_index, bp.param, pp))
            ev = np.linalg.eigvals(A).astype(np.complex128)
            br.points = np.vstack([np.concatenate([bp.x, [bp.param]]), br.points])
            br.eigenvalues = np.vstack([ev, br.eigenvalues])
            br.stability = np.concatenate([[int(stability_class(ev, default_stability_tol(ev)))], br.stability])
            br.tangents = np.vstack([tan, br.tangents])
            br.test_values = np.vstack([br.test_values[:1], br.test_values])
            for s in br.special:
                s.index += 1
            _stop_at_known_bp(br, known, queue, settings.ds, funcs, pp, param_index)
        branches.append(br)
        for s in br.special:
            if s.kind != SpecialKind.BP or not s.located:
                continue
            ub = np.concatenate([s.x, [s.param]])
            if any(np.linalg.norm(ub - v) <= 1e-6 * max(1.0, np.linalg.norm(ub)) for v in seen_bps):
                continue
            seen_bps.append(ub)
            dirs = branch_directions(funcs, s, pp, param_index)
            known.append((ub, [(start[0], start[1]) for start in dirs], br.id))
            for start in dirs:
                queue.append((start[0], start[1], d, br.id, f"BP of branch {br.id}", s))
        if on_branch is not None:
            on_branch(len(branches), len(queue))
    if queue and notes is not None:
        at = sorted({q[4] for q in queue})
        notes.append(f"branch budget max_branches = {max_branches} used up: {len(queue)} pending "
                     f"direction(s) not continued ({', '.join(at)})")
    return branches
