"""The continuation loop of one branch of equilibria (one numba call): predictor, corrector, step
control, test functions and detection, window landing and stop rules (see :mod:`.continuation`)."""

from __future__ import annotations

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
            okt, bpn = _tangent(D, v, w2, tn, M, piv)
            good = okt and _dotw(tn, t, w2) >= COS_MAX_TURN
        if not good:
            fails += 1
            last_nonfinite = code == 2
            ds *= 0.5
            if ds < ds_min:
                status = 5 if last_nonfinite else 3
                break
            continue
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
