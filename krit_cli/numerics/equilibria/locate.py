"""Location of a special point bracketed by two branch points: Illinois regula falsi along the curve
(points corrected onto the curve orthogonally to the secant), then Newton on the extended system
(:func:`krit_cli.numerics.equilibria.detect.extended_newton`) to ``locate_tol``."""

from __future__ import annotations

import numpy as np
from numba import njit, types

from ..core.derivatives import jacobian
from ..core.linalg import inf_norm, lu_det, lu_factor, lu_solve
from ..core.signatures import C128_1D, F64_1D, F64_2D, JAC_TYPE, RHS_TYPE
from .common import S_LOCTOL, S_MAXIT, S_TOL, S_WEIGHT
from .detect import extended_newton
from .steps import _DH, _corrector, _dotw, _eig_tests, _tangent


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
def _illinois(kind, rhs, jac, has_jac, ua, ub, sec, k, p, w2, tol, max_it, loc_tol, ga, gb, u, t):
    """Stage 1: Illinois regula falsi on s in [0, 1] for the zero of the test function, each
    trial point corrected onto the curve orthogonally to the secant ``sec`` (:func:`_curve_test`).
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
    return lam, kappa, it1, sec_conv


@njit(cache=True)
def _refine_lp(rhs, jac, has_jac, u, t, k, p0, loc_tol):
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
    conv2, _, it2 = extended_newton(1, rhs, jac, has_jac, z, n, k, p0, cr, cr, loc_tol, 30)
    return conv2, it2, z


@njit(cache=True)
def _refine_bp(rhs, jac, has_jac, u, t, k, x, p, A, w2, p0, loc_tol):
    """Stage 2 at a branch point: the left null vector psi of DH (first n entries of the left null
    vector of [DH; t^T W], two inverse iterations), then Newton on the BP extended system (kind 2)."""
    n = u.shape[0] - 1
    N = n + 1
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
    return conv2, it2, z


@njit(cache=True)
def _refine_hb(rhs, jac, has_jac, u, k, A, kappa, p0, loc_tol, out_q, info):
    """Stage 2 at a Hopf point (kappa = omega^2 > 0; else a neutral saddle, kind 4): the
    eigenvector q of A for i omega, then Newton on (F, A q - i omega q, normalisation) (kind 3);
    out_q and info[3] = omega. Returns (conv, it, z, kind found)."""
    n = u.shape[0] - 1
    N = n + 1
    if kappa <= 0.0:
        return False, 0, np.empty(0), 4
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
    return conv2, it2, z, 3


@njit(cache=True)
def _final_tests(kind, rhs, jac, has_jac, ua, ub, k, p, A, w2, t, out_u, out_t, info):
    """Residual ||F|| (info[2]) and test value (info[1]) at the final point out_u, with its
    tangent in out_t (at a BP the stage-1 tangent is kept: the tangent is not unique there)."""
    n = ua.shape[0] - 1
    N = n + 1
    sec = np.empty(N)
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
        # test = det [DH; t^T W] with the stage-1 tangent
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


@njit(cache=True)
def locate_core(rhs, jac, has_jac, kind, ua, ub, p0, k, st, out_u, out_t, out_q, info):
    """Locate a zero of test function ``kind`` (1 LP, 2 BP, 3 HB) between curve points ua, ub.

    Stage 1: Illinois regula falsi on s in [0, 1] (:func:`_illinois`). Stage 2: Newton on the
    extended system (:func:`_refine_lp`, :func:`_refine_bp`, :func:`_refine_hb`), accepted only
    within the bracket's reach. info: [located, test value, residual ||F||, omega, kind found
    (3 HB / 4 NS), stage-1 iterations, stage-2 iterations, stage-1 parameter, stage-2 converged].

    References
    ----------
    .. [1] Govaerts, *Numerical Methods for Bifurcations of Dynamical Equilibria*, SIAM 2000, ch. 3-4.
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
    lam, kappa, it1, sec_conv = _illinois(kind, rhs, jac, has_jac, ua, ub, sec, k, p, w2, tol, max_it, loc_tol,
                                          ga, gb, u, t)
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
    if kind == 1:
        conv2, it2, z = _refine_lp(rhs, jac, has_jac, u, t, k, p0, loc_tol)
    elif kind == 2:
        conv2, it2, z = _refine_bp(rhs, jac, has_jac, u, t, k, x, p, A, w2, p0, loc_tol)
    else:
        conv2, it2, z, kind_found = _refine_hb(rhs, jac, has_jac, u, k, A, kappa, p0, loc_tol, out_q, info)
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
    _final_tests(kind, rhs, jac, has_jac, ua, ub, k, p, A, w2, t, out_u, out_t, info)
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


def _fx(funcs, x, p):
    from ..core.derivatives import jacobian_entry

    n = len(x)
    J = np.empty((n, n))
    jacobian_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), np.ascontiguousarray(x, dtype=np.float64),
                   np.ascontiguousarray(p, dtype=np.float64), J)
    return J
