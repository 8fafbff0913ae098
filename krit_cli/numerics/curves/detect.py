"""Codimension-2 test functions on fold curves (CP, BT, ZH) and Hopf curves (BT, ZH, GH, HH) and the
location of their zeros by Illinois regula falsi on the arclength (see :mod:`.kernels` for the formulas)."""

import numpy as np
from numba import njit

from ..core.linalg import inf_norm
from ..equilibria.detect import bilinear, lyapunov_coefficient
from .common import KIND_FOLD, KIND_HOPF, N_TESTS, _norm, _set_point
from .corrector import _correct
from .system import _system


@njit(cache=True)
def _pair_test(ev, skip):
    """(sign(prod_{i<j}(l_i + l_j)) min |l_i + l_j|, Re(l_i l_j) of the minimiser) over ev[~skip]; (1, nan) if < 2."""
    n = ev.shape[0]
    ph = 1.0 + 0.0j
    best = np.inf
    kap = np.nan
    cnt = 0
    for i in range(n):
        if skip[i]:
            continue
        for j in range(i + 1, n):
            if skip[j]:
                continue
            s = ev[i] + ev[j]
            a = abs(s)
            cnt += 1
            if a < best:
                best = a
                kap = (ev[i] * ev[j]).real
            if a > 0.0:
                ph *= s / a
            else:
                ph = 0.0
    if cnt == 0:
        return 1.0, np.nan
    sg = 1.0 if ph.real >= 0.0 else -1.0
    return sg * best, kap


@njit(cache=True)
def _point_tests(kind, rhs, jac, has_jac, z, p, ia, ib, A, V, W, want_l1, ev, tests, aux):
    """Eigenvalues ev of A and the codim-2 test values (module doc) at a point on the curve.

    aux[k]: validity value of test k (Re(l_i l_j) of the critical second pair for ZH/HH, kappa).
    Returns l1 (NaN for folds or kappa <= 0).
    """
    n = A.shape[0]
    Ac = np.empty((n, n), dtype=np.complex128)
    for i in range(n):
        for j in range(n):
            Ac[i, j] = A[i, j]
    e = np.linalg.eigvals(Ac)
    for i in range(n):
        ev[i] = e[i]
    for k in range(N_TESTS):
        tests[k] = np.nan
        aux[k] = np.nan
    x = np.empty(n)
    pw = np.empty(p.shape[0])
    _set_point(z, p, n, ia, ib, x, pw)
    skip = np.zeros(n, dtype=np.bool_)
    l1 = np.nan
    if kind == KIND_FOLD:
        v = V[:, 0].copy()
        w = W[:, 0].copy()
        nv = _norm(v)
        nw = _norm(w)
        bvv = np.empty(n)
        bilinear(rhs, x, pw, v, v, bvv)
        s = 0.0
        q = 0.0
        for i in range(n):
            s += w[i] * bvv[i]
            q += w[i] * v[i]
        tests[0] = s / (nw * nv * nv)
        tests[1] = q / (nw * nv)
        im = 0
        for i in range(1, n):
            if abs(ev[i]) < abs(ev[im]):
                im = i
        skip[im] = True
        tests[2], aux[2] = _pair_test(ev, skip)
        return l1
    kappa = z[n + 2]
    tests[0] = kappa
    aux[0] = kappa
    # the two eigenvalues closest to +-sqrt(-kappa)
    for r in range(2):
        im = -1
        bd = np.inf
        for i in range(n):
            if skip[i]:
                continue
            d = abs(ev[i] * ev[i] + kappa)
            if d < bd:
                bd = d
                im = i
        if im >= 0:
            skip[im] = True
    # ZH: product of the remaining eigenvalues
    ph = 1.0 + 0.0j
    best = np.inf
    cnt = 0
    for i in range(n):
        if skip[i]:
            continue
        cnt += 1
        a = abs(ev[i])
        if a < best:
            best = a
        if a > 0.0:
            ph *= ev[i] / a
        else:
            ph = 0.0
    if cnt > 0:
        tests[1] = (1.0 if ph.real >= 0.0 else -1.0) * best
        aux[1] = kappa
    else:
        tests[1] = 1.0
    tests[3], aux[3] = _pair_test(ev, skip)
    if aux[3] == aux[3]:
        aux[3] = min(aux[3], kappa)
    if kappa > 0.0 and want_l1:
        om = np.sqrt(kappa)
        # q = (A + i om I) v, p = (A^T - i om I) w for the null vectors v, w of larger image
        bq = -1.0
        q = np.empty(n, dtype=np.complex128)
        for j in range(2):
            qq = np.empty(n, dtype=np.complex128)
            for i in range(n):
                s = 0.0
                for k in range(n):
                    s += A[i, k] * V[k, j]
                qq[i] = s + 1j * om * V[i, j]
            nq = 0.0
            for i in range(n):
                nq += abs(qq[i]) ** 2
            if nq > bq:
                bq = nq
                q[:] = qq
        bp = -1.0
        padj = np.empty(n, dtype=np.complex128)
        for j in range(2):
            pp = np.empty(n, dtype=np.complex128)
            for i in range(n):
                s = 0.0
                for k in range(n):
                    s += A[k, i] * W[k, j]
                pp[i] = s - 1j * om * W[i, j]
            npp = 0.0
            for i in range(n):
                npp += abs(pp[i]) ** 2
            if npp > bp:
                bp = npp
                padj[:] = pp
        l1 = lyapunov_coefficient(rhs, A, x, pw, om, q, padj)
        tests[2] = l1
        aux[2] = kappa
    return l1


@njit(cache=True)
def _eval_point(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, want_l1, ev, tests, aux, V, W):
    """Bordered vectors V, W at z (with the current borders) and the test values; returns (ok, l1)."""
    n = Bb.shape[0]
    N = z.shape[0]
    nf = n + 1 if kind == KIND_FOLD else n + 4
    Gf = np.empty(nf)
    DGf = np.empty((nf, N))
    A = np.empty((n, n))
    Gm = np.empty((2, 2))
    if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, False, Gf, DGf, A, V, W, Gm):
        return False, np.nan
    l1 = _point_tests(kind, rhs, jac, has_jac, z, p, ia, ib, A, V, W, want_l1, ev, tests, aux)
    return True, l1


@njit(cache=True)
def _locate(kind, rhs, jac, has_jac, z0, t0, s_hi, f_lo, f_hi, k, p, ia, ib, Bb, Cb, sel, tol, loc_tol,
            max_it, z_out, ev_out):
    """Zero of test k between z0 (s = 0) and the next point (s = s_hi): Illinois regula falsi.

    Returns (located, test value, validity aux value).
    """
    n = Bb.shape[0]
    N = z0.shape[0]
    a = 0.0
    b = s_hi
    fa = f_lo
    fb = f_hi
    tests = np.empty(N_TESTS)
    aux = np.empty(N_TESTS)
    V = np.empty((n, 2))
    W = np.empty((n, 2))
    tt = t0.copy()
    zz = z0.copy()
    fval = np.nan
    auxv = np.nan
    located = False
    want_l1 = kind == KIND_HOPF and k == 2
    for it in range(60):
        s = (a * fb - b * fa) / (fb - fa)
        if not (s > min(a, b) and s < max(a, b)):
            s = 0.5 * (a + b)
        for j in range(N):
            zz[j] = z0[j] + s * t0[j]
        ok, _ = _correct(kind, rhs, jac, has_jac, zz, tt, p, ia, ib, Bb, Cb, sel, tol, max(max_it, 10), z0, s)
        if not ok:
            break
        ok, _ = _eval_point(kind, rhs, jac, has_jac, zz, p, ia, ib, Bb, Cb, want_l1, ev_out, tests, aux, V, W)
        if not ok:
            break
        fs = tests[k]
        if not np.isfinite(fs):
            break
        for j in range(N):
            z_out[j] = zz[j]
        fval = fs
        auxv = aux[k]
        if fs == 0.0:
            located = True
            break
        if fs * fb < 0.0:
            a = b
            fa = fb
        else:
            fa *= 0.5
        b = s
        fb = fs
        if abs(b - a) <= loc_tol * (1.0 + inf_norm(zz)):
            located = True
            break
    return located, fval, auxv
