"""Assembly of the collocation system G(U, T, p) = 0 and its Jacobian, block by mesh interval:
collocation rows sum_i l_i'(z) x_i / h_j - T f(x(z), p), periodicity, the integral phase condition and the
pseudo-arclength row (Doedel, Keller & Kernevez, IJBC 1, 1991); the residual alone; the workspace."""

import numpy as np
from numba import njit

from ...core.derivatives import FD_STEP, jacobian
from .common import FWD_STEP, NRHS
from .records import CollWork


@njit(cache=True)
def alloc_workspace(N, m, n):
    """Work arrays of the collocation solver for N intervals, m points, n states."""
    R = NRHS
    mn = m * n
    ncl = (m + 1) * n + 2 + R
    E = np.zeros((N, mn, ncl))
    bU = np.zeros((2, N * m + 1, n))
    bg = np.zeros((2, 2))
    br = np.zeros((2, R))
    Q = np.zeros((N, n, 3 * n + 2 + R))
    S = np.zeros((n, 2 * n + 2 + R))
    W = np.zeros((2 * n, 3 * n + 2 + R))
    Fm = np.zeros((2 * n + 2, 2 * n + 2 + R))
    sol = np.zeros((R, N * m + 1, n))
    solg = np.zeros((R, 2))
    Mon = np.zeros((n, n))
    # factors recorded for chord (modified Newton) iterations, see :func:`chord_solve`
    ni = max((m - 1) * n, 1)
    pivE = np.zeros((N, ni), dtype=np.int64)
    fE = np.zeros((N, 2, ni))
    pivW = np.zeros((N, n), dtype=np.int64)
    Lb = np.zeros((N, n, n))
    fW = np.zeros((N, 2, n))
    pivF = np.zeros(2 * n + 2, dtype=np.int64)
    Fres = np.zeros((N, mn))
    brr = np.zeros(2 * n + 2)
    vsc = np.zeros(2 * n + 2)
    bsc = np.zeros(max(mn, 2 * n + 2))
    pivS = np.zeros(n, dtype=np.int64)
    cnt = np.zeros(2, dtype=np.int64)  # factorizations (full Newton iterations), chord iterations
    bUo = np.zeros((2, N * m + 1, n))  # bordering rows as assembled (before condensation)
    ipE = np.zeros((N, ni))  # inverse pivots of the condensed interval rows
    ipW = np.zeros((N, n))  # ... and of the sweep rows
    Fk = np.zeros((N, mn))  # f(x) at the Gauss points of the last residual (see :func:`assemble`)
    return CollWork(E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc,
                    pivS, cnt, bUo, ipE, ipW, Fk)


@njit(cache=True)
def _l2dot(mesh, A, B, L, w, m):
    """int_0^1 <a(t), b(t)> dt for two collocation profiles (Gauss quadrature, exact)."""
    N = mesh.shape[0] - 1
    n = A.shape[1]
    acc = 0.0
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        for k in range(m):
            s = 0.0
            for a in range(n):
                va = 0.0
                vb = 0.0
                for i in range(m + 1):
                    va += L[k, i] * A[j * m + i, a]
                    vb += L[k, i] * B[j * m + i, a]
                s += va * vb
            acc += h * w[k] * s
    return acc


@njit(cache=True)
def border_rows(mesh, Uprev, tU0, L, D, w, bUo):
    """Coefficients of the two bordering rows (Gauss quadrature of the collocation
    polynomials): phase int <x, x_prev'> dt -> bUo[0], arclength int <x, tau_U> dt -> bUo[1]."""
    N = mesh.shape[0] - 1
    n = Uprev.shape[1]
    m = L.shape[0]
    m1 = m + 1
    bUo[:, :, :] = 0.0
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        base = j * m
        for k in range(m):
            for a in range(n):
                dprev = 0.0
                tv = 0.0
                for i in range(m1):
                    dprev += D[k, i] * Uprev[base + i, a]
                    tv += L[k, i] * tU0[base + i, a]
                for i in range(m1):
                    bUo[0, base + i, a] += w[k] * L[k, i] * dprev
                    bUo[1, base + i, a] += h * w[k] * L[k, i] * tv


@njit(cache=True)
def assemble(rhs, jac, has_jac, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w, ws, reuse_f=False,
             borders_ready=False, central_dp=True):
    """Residual and condensation-ready Jacobian blocks of the collocation system.

    Fills ``E`` (interval blocks with the two right-hand sides -F and 0) and the bordering
    rows (phase, arclength). Returns the inf-norm of the residual. ``reuse_f``: f at the
    Gauss points is taken from the last :func:`residual`, which was at this same (U, p);
    ``borders_ready``: ``bUo`` already holds :func:`border_rows` of (Uprev, tU0).
    df/dp (the p column) by central differences, or with ``central_dp`` False by forward
    differences with step sqrt(eps) (one evaluation less per Gauss point; relative error
    ~1e-8, which only changes the Newton contraction, not the solution)."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    N = mesh.shape[0] - 1
    n = U.shape[1]
    m = L.shape[0]
    m1 = m + 1
    cT = m1 * n
    cp = cT + 1
    cr = cT + 2
    xk = np.empty(n)
    fk = np.empty(n)
    fpk = np.empty(n)
    Jk = np.empty((n, n))
    pp = p.copy()
    fmk = np.empty(n)
    pk = p[kpar]
    hp = FD_STEP * max(1.0, abs(pk))
    if not central_dp:
        hp = FWD_STEP * max(1.0, abs(pk))
        hp = (pk + hp) - pk  # exactly representable step
    res = 0.0
    bg[:, :] = 0.0
    br[:, :] = 0.0
    phase = 0.0
    arc = 0.0
    inv2hp = 1.0 / (2.0 * hp)
    inv1hp = 1.0 / hp
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        ih = 1.0 / h
        Ej = E[j]
        base = j * m
        for k in range(m):
            for a in range(n):
                v = 0.0
                for i in range(m1):
                    v += L[k, i] * U[base + i, a]
                xk[a] = v
            if reuse_f:
                for a in range(n):
                    fk[a] = Fk[j, k * n + a]
            else:
                rhs(xk, pp, fk)
            jacobian(rhs, jac, has_jac, xk, pp, Jk)
            # df/dp by central differences (as derivatives.param_derivative), no allocation
            pp[kpar] = pk + hp
            rhs(xk, pp, fpk)
            if central_dp:
                pp[kpar] = pk - hp
                rhs(xk, pp, fmk)
                for a in range(n):
                    fpk[a] = (fpk[a] - fmk[a]) * inv2hp
            else:
                for a in range(n):
                    fpk[a] = (fpk[a] - fk[a]) * inv1hp
            pp[kpar] = pk
            r0 = k * n
            for a in range(n):
                row = r0 + a
                dv = 0.0
                for i in range(m1):
                    dv += D[k, i] * U[base + i, a]
                F = dv / h - T * fk[a]
                if abs(F) > res or F != F:
                    res = abs(F) if F == F else np.inf
                Ej[row, cr] = -F
                Ej[row, cr + 1] = 0.0
                Ej[row, cT] = -fk[a]
                Ej[row, cp] = -T * fpk[a]
                for i in range(m1):
                    ci = i * n
                    lij = T * L[k, i]
                    for b in range(n):
                        Ej[row, ci + b] = -lij * Jk[a, b]
                    Ej[row, ci + a] += D[k, i] * ih
    if not borders_ready:
        border_rows(mesh, Uprev, tU0, L, D, w, bUo)
    for r in range(N * m + 1):
        for a in range(n):
            bU[0, r, a] = bUo[0, r, a]
            bU[1, r, a] = bUo[1, r, a]
            phase += bUo[0, r, a] * U[r, a]
            arc += bUo[1, r, a] * (U[r, a] - U0[r, a])
    arc += pw * tp0 * (p[kpar] - p0) - ds
    bg[1, 1] = pw * tp0
    br[0, 0] = -phase
    br[1, 0] = -arc
    br[1, 1] = 1.0
    for a in range(n):
        F = U[N * m, a] - U[0, a]
        if abs(F) > res or F != F:
            res = abs(F) if F == F else np.inf
    if abs(phase) > res or phase != phase:
        res = abs(phase) if phase == phase else np.inf
    if abs(arc) > res or arc != arc:
        res = abs(arc) if arc == arc else np.inf
    return res


@njit(cache=True)
def residual(rhs, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w, ws):
    """Residual only (no Jacobian) of the system of :func:`assemble`, for chord iterations:
    -F of the collocation equations to ``Fres`` (rows as in E), -phase and -arclength to
    ``brr[2n]``, ``brr[2n + 1]``. Returns the same inf-norm as :func:`assemble`. The phase
    and arclength rows (linear in U, fixed by Uprev, tU0) are those saved by the last
    :func:`assemble` with the same Uprev, U0, tU0, which :func:`correct` guarantees."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    N = mesh.shape[0] - 1
    n = U.shape[1]
    m = L.shape[0]
    m1 = m + 1
    xk = vsc[:n]
    fk = bsc[:n]
    res = 0.0
    phase = 0.0
    arc = 0.0
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        base = j * m
        Fj = Fres[j]
        for k in range(m):
            for a in range(n):
                v = 0.0
                for i in range(m1):
                    v += L[k, i] * U[base + i, a]
                xk[a] = v
            rhs(xk, p, fk)
            r0 = k * n
            for a in range(n):
                Fk[j, r0 + a] = fk[a]
            for a in range(n):
                dv = 0.0
                for i in range(m1):
                    dv += D[k, i] * U[base + i, a]
                F = dv / h - T * fk[a]
                if abs(F) > res or F != F:
                    res = abs(F) if F == F else np.inf
                Fj[r0 + a] = -F
    # phase and arclength are linear in U: their rows as assembled at the first iteration
    for r in range(N * m + 1):
        for a in range(n):
            phase += bUo[0, r, a] * U[r, a]
            arc += bUo[1, r, a] * (U[r, a] - U0[r, a])
    arc += pw * tp0 * (p[kpar] - p0) - ds
    nf = 2 * n + 2
    brr[nf - 2] = -phase
    brr[nf - 1] = -arc
    for a in range(n):
        F = U[N * m, a] - U[0, a]
        if abs(F) > res or F != F:
            res = abs(F) if F == F else np.inf
    if abs(phase) > res or phase != phase:
        res = abs(phase) if phase == phase else np.inf
    if abs(arc) > res or arc != arc:
        res = abs(arc) if arc == arc else np.inf
    return res
