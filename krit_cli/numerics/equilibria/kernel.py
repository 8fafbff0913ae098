"""The continuation loop of one branch of equilibria (one numba call): predictor, corrector, step
control, test functions and detection, window landing and stop rules (see :mod:`.continuation`)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, types

from ..core.linalg import inf_norm
from ..core.newton import newton_core
from ..core.signatures import C128_2D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE
from .common import (
    COS_MAX_TURN,
    I64_2D,
    NOTE_LANDED,
    NOTE_LANDING_FAILED,
    NOTE_NONE,
    NOTE_START_OUTSIDE,
    NOTE_START_SINGULAR,
    NOTE_STATE_BOUND,
    S_BOUND,
    S_BP,
    S_DIR,
    S_DS,
    S_DSMAX,
    S_DSMIN,
    S_GROW,
    S_HB,
    S_LP,
    S_MAXIT,
    S_MAXPTS,
    S_PMAX,
    S_PMIN,
    S_TOL,
    S_WEIGHT,
)
from .steps import _DH, _corrector, _crossings_missed, _detect, _dotw, _store, _tangent


class EqWork(NamedTuple):
    """Work arrays of one branch (n states, N = n + 1 unknowns u = (x, lambda)): x, p (a copy of
    the parameters, p[k] = lambda), A = F_x, F(x +- h), D = DH (n, N), the bordered M (N, N) with
    pivots, difference steps h, two N-vectors b1, b2, the eigenvalue buffer and a copy of A."""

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
def _eq_work(n, p0):
    """Allocate an :class:`EqWork` for n states."""
    N = n + 1
    return EqWork(
        np.empty(n), p0.copy(), np.empty((n, n)), np.empty(n), np.empty(n), np.empty((n, N)),
        np.empty((N, N)), np.empty(N, dtype=np.int64), np.empty(n), np.empty(N), np.empty(N),
        np.empty(n, dtype=np.complex128), np.empty((n, n)),
    )  # fmt: skip


@njit(cache=True)
def _start(rhs, jac, has_jac, x0, k, tangent0, direction, w2, tol, max_it, u, v, t, w):
    """The first point and its unit tangent t: Moore-Penrose correction along a given tangent0
    (or Newton at fixed lambda and the direction +-e_lambda). Returns (status, note, bp):
    status 0 on success, 4 when the start fails (note NOTE_START_SINGULAR: DH singular)."""
    n = x0.shape[0]
    N = n + 1
    for i in range(n):
        u[i] = x0[i]
    u[n] = w.p[k]
    tnorm = 0.0
    for j in range(N):
        tnorm += tangent0[j] ** 2
    if tnorm > 0.0:
        for j in range(N):
            v[j] = tangent0[j]
        nv = np.sqrt(_dotw(v, v, w2))
        for j in range(N):
            v[j] /= nv
        code, _ = _corrector(rhs, jac, has_jac, u, v, n, k, w.x, w.p, w2, tol, max(max_it, 20), w.A, w.fp, w.fm,
                             w.D, w.M, w.piv, w.h, w.b1, w.b2)
        if code != 0:
            return 4, NOTE_NONE, 0.0
    else:
        xs = x0.copy()
        w.p[k] = u[n]
        conv, _, _ = newton_core(rhs, jac, has_jac, xs, w.p, tol, 50)
        if not conv:
            return 4, NOTE_NONE, 0.0
        for i in range(n):
            u[i] = xs[i]
        for j in range(N):
            v[j] = 0.0
        v[n] = direction / np.sqrt(w2)
    _DH(rhs, jac, has_jac, u, n, k, w.x, w.p, w.A, w.fp, w.fm, w.D)
    ok, bp = _tangent(w.D, v, w2, t, w.M, w.piv)
    if not ok:
        return 4, NOTE_START_SINGULAR, bp
    return 0, NOTE_NONE, bp


@njit(cache=True)
def _land(rhs, jac, has_jac, u, un, tn, endv, k, w2, tol, ds, w):
    """The step crossed the window end endv: Newton at lambda = endv from the secant guess; the
    landed point goes into un with its tangent in tn. Returns (landed, bp) (Keller 1977)."""
    n = u.shape[0] - 1
    N = n + 1
    lam = un[n]
    s = (endv - u[n]) / (lam - u[n])
    xg = np.empty(n)
    for i in range(n):
        xg[i] = u[i] + s * (un[i] - u[i])
    w.p[k] = endv
    conv, _, _ = newton_core(rhs, jac, has_jac, xg, w.p, tol, 20)
    if conv:
        for i in range(n):
            w.b1[i] = xg[i] - u[i]
        w.b1[n] = endv - u[n]
        if np.sqrt(_dotw(w.b1, w.b1, w2)) <= 2.0 * ds:
            for i in range(n):
                un[i] = xg[i]
            un[n] = endv
            _DH(rhs, jac, has_jac, un, n, k, w.x, w.p, w.A, w.fp, w.fm, w.D)
            okt, bpn = _tangent(w.D, tn, w2, w.b2, w.M, w.piv)
            if okt:
                for j in range(N):
                    tn[j] = w.b2[j]
                return True, bpn
    return False, 0.0


@njit(cache=True)
def _passes_start(u, un, u0, tn, t0, far, w2, tol, b1, b2):
    """Closure test: does the segment u -> un pass within 0.1 |un - u| (+ 1e3 tol) of the start
    point u0 while moving in the start direction? Returns (closed, |un - u|^2 in the W norm)."""
    N = u.shape[0]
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
            return True, seglen2
    return False, seglen2


@njit(cache=True)
def _repeat_first_row(m, pts, tans, eig, stab, tests):
    """Row m := row 0 (a closed branch ends on its start point)."""
    for j in range(pts.shape[1]):
        pts[m, j] = pts[0, j]
        tans[m, j] = tans[0, j]
    for i in range(eig.shape[1]):
        eig[m, i] = eig[0, i]
    stab[m] = stab[0]
    for j in range(3):
        tests[m, j] = tests[0, j]


@njit(cache=True)
def continue_core(rhs, jac, has_jac, x0, p0, k, tangent0, st, pts, tans, eig, stab, tests, events):
    """One branch of pseudo-arclength continuation of H(u) = F(x, p[k] = lambda) = 0 (module docstring).

    Parameters
    ----------
    rhs, jac, has_jac : model functions (RHS_TYPE, JAC_TYPE) and whether ``jac`` is analytic.
    x0 : float64[n]; p0 : float64[n_p]; k : index of the continuation parameter lambda = p[k].
    tangent0 : float64[n + 1], a start tangent, or zeros (Newton at fixed lambda, direction st[S_DIR]).
    st : float64[N_SETTINGS], the S_* layout of :mod:`.common` (from :func:`settings_vector`).
    pts, tans (max_pts, n + 1); eig complex128 (max_pts, n); stab int64; tests (max_pts, 3):
        outputs per point (overwritten); events int64 (max_events, 3): (kind, i, i + 1) brackets.

    Returns
    -------
    (n_points, n_events, status, corrector_failures, note): status a BranchStatus code, note a NOTE_*.

    References
    ----------
    .. [1] Allgower & Georg, *Introduction to Numerical Continuation Methods*, SIAM 2003, sec. 5.2.
    """
    n = x0.shape[0]
    N = n + 1
    ds, ds_min, ds_max = st[S_DS], st[S_DSMIN], st[S_DSMAX]
    max_pts = min(int(st[S_MAXPTS]), pts.shape[0])
    tol = st[S_TOL]
    max_it = int(st[S_MAXIT])
    pmin, pmax, bound, grow = st[S_PMIN], st[S_PMAX], st[S_BOUND], st[S_GROW]
    det_lp, det_bp, det_hb = st[S_LP] != 0.0, st[S_BP] != 0.0, st[S_HB] != 0.0
    w2 = st[S_WEIGHT] ** 2
    w = _eq_work(n, p0)
    x, p, A, fp, fm, D, M, piv, h, b1, b2, evbuf, Ac = w
    u = np.empty(N)
    t = np.empty(N)
    v = np.empty(N)
    un = np.empty(N)
    tn = np.empty(N)

    code, note, bp = _start(rhs, jac, has_jac, x0, k, tangent0, st[S_DIR], w2, tol, max_it, u, v, t, w)
    if code != 0:
        return 0, 0, code, 0, note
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
        # predictor u + ds t, Moore-Penrose corrector, acceptance (distance, tangent turn)
        for j in range(N):
            un[j] = u[j] + ds * t[j]
            v[j] = t[j]
        code, iters = _corrector(rhs, jac, has_jac, un, v, n, k, x, p, w2, tol, max_it, A, fp, fm, D, M, piv, h, b1, b2)
        good = code == 0
        if good:
            for j in range(N):
                b1[j] = un[j] - (u[j] + ds * t[j])
            good = np.sqrt(_dotw(b1, b1, w2)) <= ds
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
        # stop rules: state bound, window end (land on it), closure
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
            landed, bpn = _land(rhs, jac, has_jac, u, un, tn, endv, k, w2, tol, ds, w)
            if landed:
                _store(m, un, tn, bpn, D, n, pts, tans, eig, stab, tests, evbuf, Ac)
                n_ev = _detect(tests, m - 1, m, det_lp, det_bp, det_hb, events, n_ev)
                m += 1
                note = NOTE_LANDED
            break
        closed, seglen2 = _passes_start(u, un, u0, tn, t0, far, w2, tol, b1, b2)
        if closed:
            _repeat_first_row(m, pts, tans, eig, stab, tests)
            n_ev = _detect(tests, m - 1, m, det_lp, det_bp, det_hb, events, n_ev)
            m += 1
            status = 2
            break
        # store, detection (halving a step that hides two crossings), step growth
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
