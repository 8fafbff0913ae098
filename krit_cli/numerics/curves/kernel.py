"""The continuation loop of a fold or Hopf curve (pseudo-arclength predictor, corrector, step control,
detection, stop rules) and its Python-callable entry point."""

import numpy as np
from numba import njit, types

from ..core.derivatives import jacobian
from ..core.linalg import inf_norm
from ..core.signatures import C128_2D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE
from .borders import _init_borders, _update_borders
from .common import (
    I64_2D,
    KIND_FOLD,
    KIND_HOPF,
    N_TESTS,
    R_CLOSED,
    R_MAXPTS,
    R_NEUTRAL,
    R_NONFINITE,
    R_PA,
    R_PB,
    R_SINGULAR,
    R_SMALL,
    R_START,
    R_XBOUND,
    SP_BT,
    SP_CP,
    SP_GH,
    SP_HH,
    SP_ZH,
    ST_CLOSED,
    ST_MAXPTS,
    ST_NONFINITE,
    ST_RANGE,
    ST_SMALL,
    ST_START,
    S_DETECT,
    S_DS,
    S_DSMAX,
    S_DSMIN,
    S_GROW,
    S_L1,
    S_LOCTOL,
    S_MAXIT,
    S_MAXPTS,
    S_MINCOS,
    S_PAMAX,
    S_PAMIN,
    S_PBMAX,
    S_PBMIN,
    S_STOPNS,
    S_TOL,
    S_XBOUND,
    _set_point,
)
from .corrector import _correct, _tangent
from .detect import _eval_point, _locate
from .system import _reduce, _select_pair, _system


@njit(cache=True)
def curve_core(kind, rhs, jac, has_jac, z0, p, ia, ib, st, direction, pts, eig, l1o, tests_o,
               sp_z, sp_val, sp_info, sp_eig, info):
    """Continue a fold (kind 1) or Hopf (kind 2) curve from the guess z0 (module doc).

    Outputs: pts (m, N) points, eig (m, n), l1o (m,), tests_o (m, 4), special points
    sp_z / sp_val / sp_info[:, (kind, index, located)] / sp_eig, and
    info = [m, status, n_special, corrector failures, stop reason, start iterations].
    """
    n = eig.shape[1]
    N = z0.shape[0]
    tol = st[S_TOL]
    max_it = int(st[S_MAXIT])
    max_pts = min(int(st[S_MAXPTS]), pts.shape[0])
    ds = st[S_DS]
    ds_min = st[S_DSMIN]
    ds_max = st[S_DSMAX]
    grow = st[S_GROW]
    detect = st[S_DETECT] != 0.0
    want_l1 = st[S_L1] != 0.0 and kind == KIND_HOPF
    min_cos = st[S_MINCOS]
    loc_tol = st[S_LOCTOL]
    for i in range(info.shape[0]):
        info[i] = 0
    Bb = np.zeros((n, 2))
    Cb = np.zeros((n, 2))
    sel = np.array([0, 3], dtype=np.int64)
    x = np.empty(n)
    pw = np.empty(p.shape[0])
    A = np.empty((n, n))
    z = z0.copy()
    _set_point(z, p, n, ia, ib, x, pw)
    jacobian(rhs, jac, has_jac, x, pw, A)
    kappa0 = z[n + 2] if kind == KIND_HOPF else 0.0
    if not _init_borders(kind, A, kappa0, Bb, Cb):
        info[1] = ST_NONFINITE
        info[4] = R_NONFINITE
        return
    nf = n + 1 if kind == KIND_FOLD else n + 4
    Gf = np.empty(nf)
    DGf = np.empty((nf, N))
    V = np.empty((n, 2))
    W = np.empty((n, 2))
    Gm = np.empty((2, 2))
    G = np.empty(N - 1)
    DG = np.empty((N - 1, N))
    t = np.zeros(N)
    # start: null vector of DG by SVD, then Moore-Penrose Newton, twice (borders refreshed)
    started = False
    its_total = 0
    for rnd in range(3):
        if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, True, Gf, DGf, A, V, W, Gm):
            break
        if kind == KIND_HOPF:
            if not _select_pair(n, DGf, sel, t):
                break
        _reduce(kind, n, Gf, DGf, sel, G, DG)
        ok = True
        for i in range(N - 1):
            for j in range(N):
                if not np.isfinite(DG[i, j]):
                    ok = False
        if not ok:
            break
        if rnd == 0:
            Vh = np.linalg.svd(DG)[2]
            for j in range(N):
                t[j] = Vh[N - 1, j]
        ok, its = _correct(kind, rhs, jac, has_jac, z, t, p, ia, ib, Bb, Cb, sel, tol, max(3 * max_it, 20), z, -1.0)
        its_total += its
        if not ok:
            break
        if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, False, Gf, DGf, A, V, W, Gm):
            break
        if not _update_borders(kind, V, W, Bb, Cb):
            break
        if rnd >= 1 and its <= 1:
            started = True
            break
        if rnd == 2:
            started = True
    info[5] = its_total
    if not started:
        info[1] = ST_START
        info[4] = R_START
        return
    if kind == KIND_HOPF:
        _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, True, Gf, DGf, A, V, W, Gm)
        _select_pair(n, DGf, sel, t)
    if not _tangent(kind, rhs, jac, has_jac, z, t, p, ia, ib, Bb, Cb, sel):
        info[1] = ST_START
        info[4] = R_SINGULAR
        return
    lead = t[n] if abs(t[n]) > 1e-9 else t[n + 1]
    if lead * direction < 0.0:
        for j in range(N):
            t[j] = -t[j]
    ev = np.empty(n, dtype=np.complex128)
    tv = np.empty(N_TESTS)
    aux = np.empty(N_TESTS)
    ok, l1 = _eval_point(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, want_l1, ev, tv, aux, V, W)
    for j in range(N):
        pts[0, j] = z[j]
    for i in range(n):
        eig[0, i] = ev[i]
    l1o[0] = l1
    for k in range(N_TESTS):
        tests_o[0, k] = tv[k]
    m = 1
    nsp = 0
    fails = 0
    status = ST_MAXPTS
    reason = R_MAXPTS
    zn = np.empty(N)
    tn = np.empty(N)
    evn = np.empty(n, dtype=np.complex128)
    tvn = np.empty(N_TESTS)
    auxn = np.empty(N_TESTS)
    auxp = aux.copy()
    zl = np.empty(N)
    evl = np.empty(n, dtype=np.complex128)
    arclen = 0.0
    while m < max_pts:
        for j in range(N):
            zn[j] = z[j] + ds * t[j]
            tn[j] = t[j]
        ok, its = _correct(kind, rhs, jac, has_jac, zn, tn, p, ia, ib, Bb, Cb, sel, tol, max_it, z, -1.0)
        if ok:
            cs = 0.0
            dist = 0.0
            for j in range(N):
                cs += t[j] * tn[j]
                dist += (zn[j] - z[j]) ** 2
            dist = np.sqrt(dist)
            if cs < min_cos or dist > 2.0 * ds or dist < 0.1 * ds:
                ok = False
        if ok:
            ok, l1 = _eval_point(kind, rhs, jac, has_jac, zn, p, ia, ib, Bb, Cb, want_l1, evn, tvn, auxn, V, W)
        if not ok:
            fails += 1
            ds *= 0.5
            if ds < ds_min:
                status = ST_SMALL
                reason = R_SMALL
                break
            continue
        if not np.isfinite(inf_norm(zn)):
            status = ST_NONFINITE
            reason = R_NONFINITE
            break
        # codimension-2 detection between z and zn
        if detect:
            s_hi = 0.0
            for j in range(N):
                s_hi += t[j] * (zn[j] - z[j])
            for k in range(N_TESTS):
                fa = tests_o[m - 1, k]
                fb = tvn[k]
                if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb >= 0.0:
                    continue
                if kind == KIND_FOLD:
                    if k == 3:
                        continue
                    spk = SP_CP if k == 0 else (SP_BT if k == 1 else SP_ZH)
                else:
                    spk = SP_BT if k == 0 else (SP_ZH if k == 1 else (SP_GH if k == 2 else SP_HH))
                loc, fv, av = _locate(kind, rhs, jac, has_jac, z, t, s_hi, fa, fb, k, p, ia, ib, Bb, Cb, sel,
                                      tol, loc_tol, max_it, zl, evl)
                if not np.isfinite(fv):
                    # location failed: report the nearer end
                    for j in range(N):
                        zl[j] = zn[j] if abs(fb) < abs(fa) else z[j]
                    fv = fb if abs(fb) < abs(fa) else fa
                    av = auxn[k] if abs(fb) < abs(fa) else auxp[k]
                    for i in range(n):
                        evl[i] = evn[i] if abs(fb) < abs(fa) else eig[m - 1, i]
                # a sign change through a pole (e.g. l1 where 2 i omega is an eigenvalue) is no zero
                if loc and abs(fv) > min(abs(fa), abs(fb)):
                    continue
                # validity: ZH / HH need an imaginary critical pair; ZH, GH, HH need kappa > 0 on Hopf curves
                if kind == KIND_FOLD and spk == SP_ZH and not (av > 0.0):
                    continue
                if kind == KIND_HOPF and spk != SP_BT and not (av > 0.0):
                    continue
                if nsp < sp_z.shape[0]:
                    for j in range(N):
                        sp_z[nsp, j] = zl[j]
                    for i in range(n):
                        sp_eig[nsp, i] = evl[i]
                    sp_val[nsp] = fv
                    sp_info[nsp, 0] = spk
                    sp_info[nsp, 1] = m - 1
                    sp_info[nsp, 2] = 1 if loc else 0
                    nsp += 1
        # store
        for j in range(N):
            pts[m, j] = zn[j]
        for i in range(n):
            eig[m, i] = evn[i]
        l1o[m] = l1
        for k in range(N_TESTS):
            tests_o[m, k] = tvn[k]
            auxp[k] = auxn[k]
        m += 1
        step = 0.0
        for j in range(N):
            step += (zn[j] - z[j]) ** 2
        step = np.sqrt(step)
        arclen += step
        # new borders at the accepted point (V, W from _eval_point there)
        if not _update_borders(kind, V, W, Bb, Cb):
            status = ST_SMALL
            reason = R_SINGULAR
            break
        if kind == KIND_HOPF:
            if _system(kind, rhs, jac, has_jac, zn, p, ia, ib, Bb, Cb, True, Gf, DGf, A, V, W, Gm):
                _select_pair(n, DGf, sel, tn)
        # stopping tests
        if zn[n] < st[S_PAMIN] or zn[n] > st[S_PAMAX]:
            status = ST_RANGE
            reason = R_PA
            break
        if zn[n + 1] < st[S_PBMIN] or zn[n + 1] > st[S_PBMAX]:
            status = ST_RANGE
            reason = R_PB
            break
        xb = 0.0
        for i in range(n):
            xb = max(xb, abs(zn[i]))
        if xb > st[S_XBOUND]:
            status = ST_RANGE
            reason = R_XBOUND
            break
        if kind == KIND_HOPF and st[S_STOPNS] != 0.0 and zn[n + 2] < 0.0:
            status = ST_RANGE
            reason = R_NEUTRAL
            break
        # closure: the start point lies on the last step
        if m > 3 and arclen > 4.0 * step:
            num = 0.0
            for j in range(N):
                num += (pts[0, j] - z[j]) * (zn[j] - z[j])
            sfr = num / (step * step)
            if sfr > 0.0 and sfr <= 1.0:
                perp = 0.0
                for j in range(N):
                    perp += (pts[0, j] - z[j] - sfr * (zn[j] - z[j])) ** 2
                if np.sqrt(perp) < 0.2 * step:
                    status = ST_CLOSED
                    reason = R_CLOSED
                    for j in range(N):
                        z[j] = zn[j]
                    break
        for j in range(N):
            z[j] = zn[j]
            t[j] = tn[j]
        if its <= 3:
            ds = min(ds * grow, ds_max)
    info[0] = m
    info[1] = status
    info[2] = nsp
    info[3] = fails
    info[4] = reason


@njit(
    types.void(
        types.int64, RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, types.int64, types.int64, F64_1D,
        types.int64, F64_2D, C128_2D, F64_1D, F64_2D, F64_2D, F64_1D, I64_2D, C128_2D, I64_1D,
    ),
    cache=True,
)
def curve_entry(kind, rhs, jac, has_jac, z0, p, ia, ib, st, direction, pts, eig, l1o, tests_o,
                sp_z, sp_val, sp_info, sp_eig, info):
    """Python-callable :func:`curve_core` (explicit signature, cached)."""
    curve_core(kind, rhs, jac, has_jac, z0, p, ia, ib, st, direction, pts, eig, l1o, tests_o,
               sp_z, sp_val, sp_info, sp_eig, info)
