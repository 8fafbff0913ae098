"""Location of a special point bracketed by two branch points ua, ub: Illinois regula falsi along the
curve (points corrected onto the curve orthogonally to the secant), then Newton on the extended system
(:func:`krit_cli.numerics.equilibria.detect.extended_newton`) to ``locate_tol`` (Govaerts 2000, ch. 3-4)."""

from __future__ import annotations

import numpy as np
from numba import njit, types

from ..core.derivatives import jacobian
from ..core.linalg import inf_norm, lu_det, lu_factor, lu_solve
from ..core.signatures import F64_1D, F64_2D, JAC_TYPE, RHS_TYPE
from .common import LOCATE_OUT_TYPE, SETTINGS_TYPE, EqProblem
from .detect import extended_newton
from .steps import _DH, _corrector, _dotw, _eig_tests, _tangent, eq_work


@njit(cache=True)
def _unit_secant(ua, ub, w2):
    """(ub - ua) / |ub - ua|_W."""
    sec = ub - ua
    sec /= np.sqrt(_dotw(sec, sec, w2))
    return sec


@njit(cache=True)
def _curve_test(kind, prob, s, ua, ub, sec, w2, tol, max_it, u, t):
    """Point u(s) on the curve near ua + s (ub - ua) (corrected orthogonally to ``sec``), its tangent t
    and the test function of ``kind`` there (LP t_lambda, BP det [DH; t^T W], HB hopf_test).
    Returns (ok, value, kappa)."""
    n = ua.shape[0] - 1
    w = eq_work(n, prob.p0)
    v = sec.copy()
    for j in range(n + 1):
        u[j] = ua[j] + s * (ub[j] - ua[j])
    code, _ = _corrector(prob, u, v, w, w2, tol, max_it)
    if code != 0:
        return False, 0.0, 0.0
    _DH(prob, u, w.x, w.p, w.A, w.fp, w.fm, w.D)
    ok, bp = _tangent(w.D, w.M, w.piv, sec, w2, t)
    if not ok:
        return False, 0.0, 0.0
    if kind == 1:
        return True, t[n], 0.0
    if kind == 2:
        return True, bp, 0.0
    _, g, kappa = _eig_tests(w.D, w.Ac, w.evbuf)
    return True, g, kappa


@njit(cache=True)
def _illinois(kind, prob, ua, ub, sec, st, max_it, ga, gb, u, t):
    """Stage 1: Illinois regula falsi on s in [0, 1] for the zero of the test function, each
    trial point corrected onto the curve orthogonally to the secant ``sec`` (:func:`_curve_test`);
    stops when lambda moves by <= 0.01 loc_tol max(1, |lambda|).
    Returns (lambda, kappa, iterations, converged); u, t hold the last point and tangent."""
    n = ua.shape[0] - 1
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
        ok, g, kappa = _curve_test(kind, prob, s, ua, ub, sec, st.w2, st.tol, max_it, u, t)
        if not ok:
            break
        lam = u[n]
        if g == 0.0 or abs(lam - lam_prev) <= 0.01 * st.loc_tol * max(1.0, abs(lam)) or hi - lo < 1e-15:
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
    return lam, kappa, it1, sec_conv


@njit(cache=True)
def _refine_lp(prob, u, t, loc_tol):
    """Stage 2 at a fold: Newton on (F, A v, <c, v> - 1) from the null vector guess v = t_x
    (:func:`krit_cli.numerics.equilibria.detect.extended_newton`, kind 1). Returns (conv, it, z)."""
    n = u.shape[0] - 1
    N = n + 1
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
    conv2, _, it2 = extended_newton(1, prob, z, cr, cr, loc_tol, 30)
    return conv2, it2, z


@njit(cache=True)
def _refine_bp(prob, u, t, w2, loc_tol):
    """Stage 2 at a branch point: the left null vector psi of DH (first n entries of the left null
    vector of [DH; t^T W], two inverse iterations), then Newton on the BP extended system (kind 2)."""
    n = u.shape[0] - 1
    N = n + 1
    w = eq_work(n, prob.p0)
    _DH(prob, u, w.x, w.p, w.A, w.fp, w.fm, w.D)
    MT = np.empty((N, N))
    for i in range(n):
        for j in range(N):
            MT[j, i] = w.D[i, j]
    for j in range(N):
        MT[j, n] = t[j] * (w2 if j == n else 1.0)
    y = np.ones(N)
    if lu_factor(MT, w.piv) != 0:
        for _ in range(2):
            lu_solve(MT, w.piv, y)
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
    conv2, _, it2 = extended_newton(2, prob, z, dummy, dummy, loc_tol, 30)
    return conv2, it2, z


@njit(cache=True)
def _refine_hb(prob, u, A, kappa, loc_tol, out):
    """Stage 2 at a Hopf point (kappa = omega^2 > 0; else a neutral saddle, kind 4): the
    eigenvector q of A for i omega, then Newton on (F, A q - i omega q, normalisation) (kind 3);
    out.q and out.info[3] = omega. Returns (conv, it, z, kind found)."""
    n = u.shape[0] - 1
    N = n + 1
    if kappa <= 0.0:
        return False, 0, np.empty(0), 4
    Ac = np.empty((n, n), dtype=np.complex128)
    for i in range(n):
        for j in range(n):
            Ac[i, j] = A[i, j] + 0.0j
    ew, V = np.linalg.eig(Ac)
    om = np.sqrt(kappa)
    best = 0
    bd = np.inf
    for i in range(n):
        d = abs(ew[i] - 1j * om)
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
    z[N] = ew[best].imag
    for i in range(n):
        z[N + 1 + i] = cr[i]
        z[2 * n + 2 + i] = ci[i]
    conv2, _, it2 = extended_newton(3, prob, z, cr, ci, loc_tol, 30)
    if conv2 and z[N] != 0.0:
        out.info[3] = abs(z[N])
        for i in range(n):
            out.q[i] = z[N + 1 + i] + 1j * z[2 * n + 2 + i]
        if z[N] < 0.0:
            for i in range(n):
                out.q[i] = np.conj(out.q[i])
    else:
        conv2 = False
        out.info[3] = om
        for i in range(n):
            out.q[i] = q[i]
    return conv2, it2, z, 3


@njit(cache=True)
def _final_tests(kind, prob, ua, ub, w2, t, out):
    """Residual ||F|| (info[2]) and test value (info[1]) at the final point out.u, with its
    tangent in out.t (at a BP the stage-1 tangent is kept: the tangent is not unique there)."""
    n = ua.shape[0] - 1
    N = n + 1
    sec = _unit_secant(ua, ub, w2)
    w = eq_work(n, prob.p0)
    for i in range(n):
        w.x[i] = out.u[i]
    w.p[prob.k] = out.u[n]
    f = np.empty(n)
    prob.rhs(w.x, w.p, f)
    out.info[2] = inf_norm(f)
    _DH(prob, out.u, w.x, w.p, w.A, w.fp, w.fm, w.D)
    if kind == 2:
        # test = det [DH; t^T W] with the stage-1 tangent
        for i in range(n):
            for j in range(N):
                w.M[i, j] = w.D[i, j]
        for j in range(N):
            w.M[n, j] = out.t[j] * (w2 if j == n else 1.0)
        out.info[1] = lu_det(w.M, lu_factor(w.M, w.piv))
    else:
        ok, _ = _tangent(w.D, w.M, w.piv, sec, w2, t)
        if ok:
            for j in range(N):
                out.t[j] = t[j]
        if kind == 1:
            out.info[1] = out.t[n]
        else:
            _, g, _ = _eig_tests(w.D, w.Ac, w.evbuf)
            out.info[1] = g


@njit(cache=True)
def _refine(kind, prob, ua, ub, u, t, kappa, st, out):
    """Stage 2: Newton on the extended system of ``kind`` from the stage-1 point u (tangent t),
    accepted into out.u only within the bracket's reach |z - u|_W <= |ub - ua|_W.
    Returns (converged, iterations, kind found: 3 HB or 4 NS for kind 3)."""
    n = u.shape[0] - 1
    kind_found = kind
    if kind == 1:
        conv2, it2, z = _refine_lp(prob, u, t, st.loc_tol)
    elif kind == 2:
        conv2, it2, z = _refine_bp(prob, u, t, st.w2, st.loc_tol)
    else:
        A = np.empty((n, n))
        p = prob.p0.copy()
        p[prob.k] = u[n]
        jacobian(prob.rhs, prob.jac, prob.has_jac, u[:n].copy(), p, A)
        conv2, it2, z, kind_found = _refine_hb(prob, u, A, kappa, st.loc_tol, out)
    if conv2:
        d = z[: n + 1] - out.u
        span = np.sqrt(_dotw(ub - ua, ub - ua, st.w2))
        if np.sqrt(_dotw(d, d, st.w2)) <= span + 1e-8 and np.isfinite(z[n]):
            out.u[:] = z[: n + 1]
        else:
            conv2 = False
    return conv2, it2, kind_found


@njit(cache=True)
def locate_core(prob, kind, ua, ub, st, out):
    """Locate a zero of test function ``kind`` (1 LP, 2 BP, 3 HB) between curve points ua, ub.

    Stage 1: Illinois regula falsi on s in [0, 1] (:func:`_illinois`). Stage 2: Newton on the
    extended system (:func:`_refine`). ``out`` (LocateOut): the point u, tangent t, Hopf
    eigenvector q and info = [located, test value, residual ||F||, omega, kind found (3 HB / 4 NS),
    stage-1 iterations, stage-2 iterations, stage-1 parameter, stage-2 converged].

    References
    ----------
    .. [1] Govaerts, *Numerical Methods for Bifurcations of Dynamical Equilibria*, SIAM 2000, ch. 3-4.
    """
    n = ua.shape[0] - 1
    N = n + 1
    max_it = max(st.max_it, 10)
    sec = _unit_secant(ua, ub, st.w2)
    u = np.empty(N)
    t = np.empty(N)
    out.info[:] = 0.0
    ok_a, ga, _ = _curve_test(kind, prob, 0.0, ua, ub, sec, st.w2, st.tol, max_it, u, t)
    ok_b, gb, _ = _curve_test(kind, prob, 1.0, ua, ub, sec, st.w2, st.tol, max_it, u, t)
    if not (ok_a and ok_b) or ga * gb > 0.0:
        out.u[:] = ua
        out.t[:] = t
        out.info[1] = ga
        return
    lam, kappa, it1, sec_conv = _illinois(kind, prob, ua, ub, sec, st, max_it, ga, gb, u, t)
    out.u[:] = u
    out.t[:] = t
    out.info[5] = it1
    out.info[7] = lam
    conv2, it2, kind_found = _refine(kind, prob, ua, ub, u, t, kappa, st, out)
    out.info[6] = it2
    out.info[8] = 1.0 if conv2 else 0.0
    _final_tests(kind, prob, ua, ub, st.w2, t, out)
    out.info[4] = kind_found
    out.info[0] = 1.0 if (conv2 or sec_conv) and out.info[2] <= max(10.0 * st.tol, 1e-8) else 0.0


@njit(
    types.void(
        RHS_TYPE, JAC_TYPE, types.boolean, types.int64, F64_1D, types.int64, F64_1D, F64_1D, SETTINGS_TYPE,
        LOCATE_OUT_TYPE,
    ),
    cache=True,
)
def locate_entry(rhs, jac, has_jac, k, p0, kind, ua, ub, st, out):
    """Python-callable :func:`locate_core` (explicit signature, cached) on EqProblem(rhs, jac, has_jac, k, p0)."""
    locate_core(EqProblem(rhs, jac, has_jac, k, p0), kind, ua, ub, st, out)


@njit(
    types.void(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, types.int64, F64_2D),
    cache=True,
)
def augmented_jacobian_entry(rhs, jac, has_jac, u, p0, k, D):
    """D = DH(u) = [A | F_lambda] at u = (x, lambda) (Python-callable, cached)."""
    w = eq_work(u.shape[0] - 1, p0)
    _DH(EqProblem(rhs, jac, has_jac, k, p0), u, w.x, w.p, w.A, w.fp, w.fm, w.D)
    D[:, :] = w.D


def _fx(funcs, x, p):
    """F_x at (x, p) in Python (central differences when the model has no analytic Jacobian)."""
    from ..core.derivatives import jacobian_entry

    n = len(x)
    J = np.empty((n, n))
    jacobian_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), np.ascontiguousarray(x, dtype=np.float64),
                   np.ascontiguousarray(p, dtype=np.float64), J)
    return J
