"""Numba kernels of the two-parameter continuation of fold and Hopf curves of equilibria.

Minimally augmented defining systems (Govaerts, *Numerical Methods for Bifurcations of
Dynamical Equilibria*, SIAM 2000, ch. 4; Govaerts, Kuznetsov & Dhooge, MATCONT):

* Fold (LP) curve, unknowns z = (x, p_a, p_b), n + 1 equations
      F(x, p) = 0,   g(z) = 0,   [[A, b], [c^T, 0]] [v; g] = [0; 1],   A = F_x,
  transposed system [[A^T, c], [b^T, 0]] [w; g] = [0; 1]. g = 0 iff A is singular.
* Hopf curve, unknowns z = (x, p_a, p_b, kappa), kappa = omega^2, n + 2 equations
      F = 0,  two entries of G,   [[M, B], [C^T, 0]] [V; G] = [0; I_2],  M = A^2 + kappa I,
  B, C of size n x 2, transposed system gives W. All of G vanishes where M has a
  two-dimensional null space, i.e. A has eigenvalues +-i sqrt(kappa) (kappa > 0: Hopf) or
  +-sqrt(-kappa) (kappa < 0: neutral saddle). The two entries used are re-chosen at every
  accepted point as the pair that maximises the smallest singular value of the Jacobian.

Derivatives of the test functions (Govaerts 2000, prop. 3.2 / sec. 4.4): g_z = -w^T (A_z v),
G_ij,z = -w_i^T (M_z v_j) with M_z v = A_z (A v) + A (A_z v) and G_ij,kappa = -w_i^T v_j.
The directional derivatives A_z u: with an analytic Jacobian, central differences of the
Jacobian (step eps^(1/3) max(1, |z_k|), error ~1e-10 relative); without one, a mixed second
difference of the right-hand side, [F(+h,+s u) - F(+h,-s u) - F(-h,+s u) + F(-h,-s u)] / (4 h s)
with h, s = eps^(1/4) scales (error ~1e-8 relative). These errors enter only the Newton
matrix, not the residual, so the computed curve is as accurate as the residual (rounding).

Borders are updated at every accepted point: b, c := w/|w|, v/|v| (fold); B, C :=
orthonormalised W, V (Hopf) (Govaerts 2000, sec. 4.4; MATCONT).

Continuation: pseudo-arclength predictor, Moore-Penrose corrector (Newton on [G; t^T dz = 0]
with the tangent refreshed at each iterate, Allgower & Georg 2003), step halving on failure
or on a tangent turn with cos < min_cos, growth after fast convergence.

Codimension-2 test functions (evaluated at every accepted point; a sign change is located by
Illinois regula falsi on the arclength along the previous tangent, each trial point corrected
onto the curve by Newton on [G; t^T (z - z_prev) = s]; a "zero" whose located value exceeds
both end values is a pole and is dropped):

* fold curve: CP  a = <w, B(v, v)> / (|w| |v|^2)          (cusp: quadratic coefficient zero;
                                                           B from bifurcation.bilinear)
              BT  <w, v> / (|w| |v|)                       (zero eigenvalue of multiplicity 2)
              ZH  sign(prod (l_i + l_j)) min |l_i + l_j| over the eigenvalues other than the
                  one closest to 0; reported only if the critical pair is imaginary.
* Hopf curve: BT  kappa;
              ZH  sign(prod l_k) min |l_k| over the eigenvalues other than the critical pair
                  (the two with the smallest |l^2 + kappa|), only for kappa > 0;
              GH  first Lyapunov coefficient l1 (bifurcation.lyapunov_coefficient, Kuznetsov's projection
                  formula), only where kappa > 0; q = (A + i omega I) v,
                  p = (A^T - i omega I) w from the bordered null vectors;
              HH  the pair test above over the non-critical eigenvalues, only for kappa > 0 and
                  an imaginary second pair.
"""

import numpy as np
from numba import njit, types

from ..equilibria.detect import bilinear, lyapunov_coefficient
from ..core.derivatives import FD_STEP, jacobian, param_derivative
from ..core.linalg import inf_norm, lu_factor, lu_solve
from ..core.signatures import C128_2D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE

I64_2D = types.int64[:, ::1]

_EPS = np.finfo(np.float64).eps
H_MIXED = _EPS ** 0.25

KIND_FOLD = 1
KIND_HOPF = 2

# settings vector layout
S_DS = 0
S_DSMIN = 1
S_DSMAX = 2
S_MAXPTS = 3
S_TOL = 4
S_MAXIT = 5
S_PAMIN = 6
S_PAMAX = 7
S_PBMIN = 8
S_PBMAX = 9
S_XBOUND = 10
S_GROW = 11
S_LOCTOL = 12
S_DETECT = 13
S_L1 = 14
S_MINCOS = 15
S_STOPNS = 16
N_SETTINGS = 17

# status codes = results.BranchStatus
ST_RANGE = 0
ST_MAXPTS = 1
ST_CLOSED = 2
ST_SMALL = 3
ST_START = 4
ST_NONFINITE = 5

# stop reasons (info[4])
R_NONE = 0
R_PA = 1
R_PB = 2
R_XBOUND = 3
R_NEUTRAL = 4
R_CLOSED = 5
R_MAXPTS = 6
R_SMALL = 7
R_START = 8
R_NONFINITE = 9
R_SINGULAR = 10

# codimension-2 kinds
SP_CP = 1
SP_BT = 2
SP_ZH = 3
SP_GH = 4
SP_HH = 5

N_TESTS = 4
MAX_SPECIAL = 64


# ----------------------------------------------------------------- small helpers


@njit(cache=True)
def _set_point(z, p, n, ia, ib, x, pw):
    for i in range(n):
        x[i] = z[i]
    for i in range(p.shape[0]):
        pw[i] = p[i]
    pw[ia] = z[n]
    pw[ib] = z[n + 1]


@njit(cache=True)
def _norm(v):
    s = 0.0
    for i in range(v.shape[0]):
        s += v[i] * v[i]
    return np.sqrt(s)


@njit(cache=True)
def _res_scale(kind, A):
    """Residual scale max(1, ||A||_inf)^k, k = 1 (fold) or 2 (Hopf: the bordered matrix holds A^2).

    The test-function rows inherit the rounding / finite-difference noise of A (and of A^2)."""
    n = A.shape[0]
    a = 1.0
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += abs(A[i, j])
        a = max(a, s)
    return a if kind == KIND_FOLD else a * a


@njit(cache=True)
def _dir_step(H, x, u):
    """Step s along the unit direction u: s = H min_i max(1, |x_i|) / |u_i|, so that no component
    moves by more than H times its own scale (states of disparate size, e.g. angles and thrust)."""
    s = np.inf
    for i in range(x.shape[0]):
        a = abs(u[i])
        if a > 0.0:
            s = min(s, max(1.0, abs(x[i])) / a)
    if not np.isfinite(s):
        s = 1.0
    return H * s


@njit(cache=True)
def _dA_apply(rhs, jac, has_jac, x, pw, col, ia, ib, U, out):
    """out[:, j] = d/dz_col (A(z) U[:, j]); col < n a state, n -> p_a, n+1 -> p_b (see module doc)."""
    n = x.shape[0]
    m = U.shape[1]
    xw = x.copy()
    pq = pw.copy()
    if col < n:
        base = x[col]
    elif col == n:
        base = pw[ia]
    else:
        base = pw[ib]
    if has_jac:
        h = FD_STEP * max(1.0, abs(base))
        Jp = np.empty((n, n))
        Jm = np.empty((n, n))
        if col < n:
            xw[col] = base + h
        elif col == n:
            pq[ia] = base + h
        else:
            pq[ib] = base + h
        jac(xw, pq, Jp)
        if col < n:
            xw[col] = base - h
        elif col == n:
            pq[ia] = base - h
        else:
            pq[ib] = base - h
        jac(xw, pq, Jm)
        for j in range(m):
            for i in range(n):
                s = 0.0
                for k in range(n):
                    s += (Jp[i, k] - Jm[i, k]) * U[k, j]
                out[i, j] = s / (2.0 * h)
        return
    h = H_MIXED * max(1.0, abs(base))
    f1 = np.empty(n)
    f2 = np.empty(n)
    f3 = np.empty(n)
    f4 = np.empty(n)
    for j in range(m):
        un = 0.0
        for i in range(n):
            un += U[i, j] * U[i, j]
        un = np.sqrt(un)
        if un == 0.0:
            for i in range(n):
                out[i, j] = 0.0
            continue
        uu = U[:, j] / un
        sx = _dir_step(H_MIXED, x, uu)
        for sh in range(4):
            sgn_h = 1.0 if sh < 2 else -1.0
            sgn_s = 1.0 if sh % 2 == 0 else -1.0
            for i in range(n):
                xw[i] = x[i] + sgn_s * sx * U[i, j] / un
            for i in range(pw.shape[0]):
                pq[i] = pw[i]
            if col < n:
                xw[col] += sgn_h * h
            elif col == n:
                pq[ia] = base + sgn_h * h
            else:
                pq[ib] = base + sgn_h * h
            if sh == 0:
                rhs(xw, pq, f1)
            elif sh == 1:
                rhs(xw, pq, f2)
            elif sh == 2:
                rhs(xw, pq, f3)
            else:
                rhs(xw, pq, f4)
        for i in range(n):
            out[i, j] = (f1[i] - f2[i] - f3[i] + f4[i]) / (4.0 * h * sx) * un


@njit(cache=True)
def _critical_matrix(kind, A, kappa, out):
    """Into the leading n x n block of ``out``: A (fold curves) or A^2 + kappa I (Hopf curves)."""
    n = A.shape[0]
    if kind == KIND_FOLD:
        for i in range(n):
            for j in range(n):
                out[i, j] = A[i, j]
    else:
        for i in range(n):
            for j in range(n):
                s = 0.0
                for k in range(n):
                    s += A[i, k] * A[k, j]
                out[i, j] = s
            out[i, i] += kappa


@njit(cache=True)
def _bordered(A, kappa, kind, Bb, Cb, V, W, Gm):
    """Bordered solves (module doc). Fold: V[:, 0] = v, W[:, 0] = w, Gm[0, 0] = g.

    Hopf: M = A^2 + kappa I, V, W (n x 2), Gm (2 x 2). Returns False if the bordered matrix is singular.
    """
    n = A.shape[0]
    nb = 1 if kind == KIND_FOLD else 2
    K = np.zeros((n + nb, n + nb))
    _critical_matrix(kind, A, kappa, K)
    for i in range(n):
        for j in range(nb):
            K[i, n + j] = Bb[i, j]
            K[n + j, i] = Cb[i, j]
    Kt = K.T.copy()
    piv = np.empty(n + nb, dtype=np.int64)
    if lu_factor(K, piv) == 0:
        return False
    r = np.empty(n + nb)
    for j in range(nb):
        r[:] = 0.0
        r[n + j] = 1.0
        lu_solve(K, piv, r)
        for i in range(n):
            V[i, j] = r[i]
        for i in range(nb):
            Gm[i, j] = r[n + i]
    if lu_factor(Kt, piv) == 0:
        return False
    for j in range(nb):
        r[:] = 0.0
        r[n + j] = 1.0
        lu_solve(Kt, piv, r)
        for i in range(n):
            W[i, j] = r[i]
    for i in range(n):
        for j in range(nb):
            if not np.isfinite(V[i, j]) or not np.isfinite(W[i, j]):
                return False
    return True


@njit(cache=True)
def _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, want_jac, Gf, DGf, A, V, W, Gm):
    """Full residual Gf and (if want_jac) its Jacobian DGf of the defining system at z.

    Fold: Gf = (F, g), n + 1 rows. Hopf: Gf = (F, G00, G01, G10, G11), n + 4 rows.
    Returns False if the bordered matrix is singular.
    """
    n = A.shape[0]
    N = z.shape[0]
    x = np.empty(n)
    pw = np.empty(p.shape[0])
    _set_point(z, p, n, ia, ib, x, pw)
    F = np.empty(n)
    rhs(x, pw, F)
    jacobian(rhs, jac, has_jac, x, pw, A)
    for i in range(n):
        Gf[i] = F[i]
    kappa = z[n + 2] if kind == KIND_HOPF else 0.0
    if not _bordered(A, kappa, kind, Bb, Cb, V, W, Gm):
        return False
    if kind == KIND_FOLD:
        Gf[n] = Gm[0, 0]
    else:
        Gf[n] = Gm[0, 0]
        Gf[n + 1] = Gm[0, 1]
        Gf[n + 2] = Gm[1, 0]
        Gf[n + 3] = Gm[1, 1]
    if not want_jac:
        return True
    DGf[:, :] = 0.0
    for i in range(n):
        for j in range(n):
            DGf[i, j] = A[i, j]
    col = np.empty(n)
    param_derivative(rhs, x, pw, ia, col)
    for i in range(n):
        DGf[i, n] = col[i]
    param_derivative(rhs, x, pw, ib, col)
    for i in range(n):
        DGf[i, n + 1] = col[i]
    if kind == KIND_FOLD:
        U = np.empty((n, 1))
        out = np.empty((n, 1))
        for i in range(n):
            U[i, 0] = V[i, 0]
        for k in range(n + 2):
            _dA_apply(rhs, jac, has_jac, x, pw, k, ia, ib, U, out)
            s = 0.0
            for i in range(n):
                s += W[i, 0] * out[i, 0]
            DGf[n, k] = -s
    else:
        U = np.empty((n, 4))
        out = np.empty((n, 4))
        for j in range(2):
            for i in range(n):
                U[i, j] = V[i, j]
                s = 0.0
                for k in range(n):
                    s += A[i, k] * V[k, j]
                U[i, 2 + j] = s
        Mv = np.empty(n)
        for k in range(n + 2):
            _dA_apply(rhs, jac, has_jac, x, pw, k, ia, ib, U, out)
            for j in range(2):
                for i in range(n):
                    s = out[i, 2 + j]
                    for l in range(n):
                        s += A[i, l] * out[l, j]
                    Mv[i] = s
                for i2 in range(2):
                    s = 0.0
                    for i in range(n):
                        s += W[i, i2] * Mv[i]
                    DGf[n + 2 * i2 + j, k] = -s
        for i2 in range(2):
            for j in range(2):
                s = 0.0
                for i in range(n):
                    s += W[i, i2] * V[i, j]
                DGf[n + 2 * i2 + j, N - 1] = -s
    return True


@njit(cache=True)
def _reduce(kind, n, Gf, DGf, sel, G, DG):
    """Square-up: F rows plus the fold row, or the two selected G rows (Hopf)."""
    N = DG.shape[1]
    for i in range(n):
        G[i] = Gf[i]
        for j in range(N):
            DG[i, j] = DGf[i, j]
    if kind == KIND_FOLD:
        G[n] = Gf[n]
        for j in range(N):
            DG[n, j] = DGf[n, j]
    else:
        for r in range(2):
            G[n + r] = Gf[n + sel[r]]
            for j in range(N):
                DG[n + r, j] = DGf[n + sel[r], j]


@njit(cache=True)
def _select_pair(n, DGf, sel, t):
    """Choose the two G entries (of four) whose rows give the best-conditioned Jacobian.

    With a tangent t (|t| = 1): maximise |det [DG; t^T]| with every row scaled to unit length
    (Hadamard ratio, 1 for orthogonal rows, 0 for dependent ones; one LU per pair). Without a
    tangent (t = 0, at the start): maximise the relative smallest singular value of DG.
    """
    N = DGf.shape[1]
    use_t = _norm(t) > 0.5
    best = -1.0
    DG = np.empty((N - 1, N))
    K = np.empty((N, N))
    piv = np.empty(N, dtype=np.int64)
    for a in range(4):
        for b in range(a + 1, 4):
            for i in range(n):
                for j in range(N):
                    DG[i, j] = DGf[i, j]
            for j in range(N):
                DG[n, j] = DGf[n + a, j]
                DG[n + 1, j] = DGf[n + b, j]
            ok = True
            for i in range(N - 1):
                for j in range(N):
                    if not np.isfinite(DG[i, j]):
                        ok = False
            if not ok:
                continue
            if use_t:
                for i in range(N):
                    rn = 0.0
                    for j in range(N):
                        K[i, j] = DG[i, j] if i < N - 1 else t[j]
                        rn += K[i, j] * K[i, j]
                    rn = np.sqrt(rn)
                    if rn > 0.0:
                        for j in range(N):
                            K[i, j] /= rn
                par = lu_factor(K, piv)
                q = 0.0
                if par != 0:
                    q = 1.0
                    for i in range(N):
                        q *= abs(K[i, i])
            else:
                sv = np.linalg.svd(DG)[1]
                q = sv[sv.shape[0] - 1] / max(sv[0], 1e-300)
            if q > best:
                best = q
                sel[0] = a
                sel[1] = b
    return best > 0.0


@njit(cache=True)
def _update_borders(kind, V, W, Bb, Cb):
    """b, c := w/|w|, v/|v| (fold); B, C := Gram-Schmidt orthonormalised W, V (Hopf)."""
    n = V.shape[0]
    nb = 1 if kind == KIND_FOLD else 2
    for src in range(2):
        M = W if src == 0 else V
        D = Bb if src == 0 else Cb
        for j in range(nb):
            for i in range(n):
                D[i, j] = M[i, j]
            for k in range(j):
                s = 0.0
                for i in range(n):
                    s += D[i, k] * D[i, j]
                for i in range(n):
                    D[i, j] -= s * D[i, k]
            nn = 0.0
            for i in range(n):
                nn += D[i, j] * D[i, j]
            nn = np.sqrt(nn)
            if nn == 0.0 or not np.isfinite(nn):
                return False
            for i in range(n):
                D[i, j] /= nn
    return True


@njit(cache=True)
def _solve_bordered_tangent(DG, t, rhs_top, last):
    """Solve [DG; t^T] y = [rhs_top; last]; returns (y, ok)."""
    N = t.shape[0]
    K = np.empty((N, N))
    for i in range(N - 1):
        for j in range(N):
            K[i, j] = DG[i, j]
    for j in range(N):
        K[N - 1, j] = t[j]
    piv = np.empty(N, dtype=np.int64)
    y = np.empty(N)
    for i in range(N - 1):
        y[i] = rhs_top[i]
    y[N - 1] = last
    if lu_factor(K, piv) == 0:
        return y, False
    lu_solve(K, piv, y)
    for i in range(N):
        if not np.isfinite(y[i]):
            return y, False
    return y, True


# ----------------------------------------------------------------- corrector


@njit(cache=True)
def _correct(kind, rhs, jac, has_jac, z, t, p, ia, ib, Bb, Cb, sel, tol, max_it, z_ref, s_fix):
    """Newton on the curve from z (in place).

    s_fix < 0: Moore-Penrose corrector, t refreshed at every iterate (in place).
    s_fix >= 0: square system [G; t^T (z - z_ref) = s_fix] with t fixed (location).
    Converged when |dz|_inf <= tol (1 + |z|_inf) and |G|_inf <= tol _res_scale. Returns (ok, iterations).
    """
    n = Bb.shape[0]
    N = z.shape[0]
    nf = n + 1 if kind == KIND_FOLD else n + 4
    Gf = np.empty(nf)
    DGf = np.empty((nf, N))
    A = np.empty((n, n))
    V = np.empty((n, 2))
    W = np.empty((n, 2))
    Gm = np.empty((2, 2))
    G = np.empty(N - 1)
    DG = np.empty((N - 1, N))
    mg = np.empty(N - 1)
    for it in range(max_it):
        if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, True, Gf, DGf, A, V, W, Gm):
            return False, it
        _reduce(kind, n, Gf, DGf, sel, G, DG)
        for i in range(N - 1):
            mg[i] = -G[i]
        if s_fix < 0.0:
            dz, ok = _solve_bordered_tangent(DG, t, mg, 0.0)
        else:
            c = -s_fix
            for j in range(N):
                c += t[j] * (z[j] - z_ref[j])
            dz, ok = _solve_bordered_tangent(DG, t, mg, -c)
        if not ok:
            return False, it
        for j in range(N):
            z[j] += dz[j]
        if s_fix < 0.0:
            zero = np.zeros(N - 1)
            tn, ok = _solve_bordered_tangent(DG, t, zero, 1.0)
            if ok:
                nt = _norm(tn)
                for j in range(N):
                    t[j] = tn[j] / nt
        if inf_norm(dz) <= tol * (1.0 + inf_norm(z)):
            # residual at the updated point
            if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, False, Gf, DGf, A, V, W, Gm):
                return False, it + 1
            _reduce(kind, n, Gf, DGf, sel, G, DG)
            if inf_norm(G) <= tol * _res_scale(kind, A):
                return True, it + 1
        if not np.isfinite(inf_norm(z)):
            return False, it + 1
    return False, max_it


@njit(cache=True)
def _tangent(kind, rhs, jac, has_jac, z, t, p, ia, ib, Bb, Cb, sel):
    """Unit tangent at z, oriented along the given t (in place). Returns ok."""
    n = Bb.shape[0]
    N = z.shape[0]
    nf = n + 1 if kind == KIND_FOLD else n + 4
    Gf = np.empty(nf)
    DGf = np.empty((nf, N))
    A = np.empty((n, n))
    V = np.empty((n, 2))
    W = np.empty((n, 2))
    Gm = np.empty((2, 2))
    G = np.empty(N - 1)
    DG = np.empty((N - 1, N))
    if not _system(kind, rhs, jac, has_jac, z, p, ia, ib, Bb, Cb, True, Gf, DGf, A, V, W, Gm):
        return False
    _reduce(kind, n, Gf, DGf, sel, G, DG)
    tn, ok = _solve_bordered_tangent(DG, t, np.zeros(N - 1), 1.0)
    if not ok:
        return False
    nt = _norm(tn)
    for j in range(N):
        t[j] = tn[j] / nt
    return True


# ----------------------------------------------------------------- test functions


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


# ----------------------------------------------------------------- main loop


@njit(cache=True)
def _init_borders(kind, A, kappa, Bb, Cb):
    """Initial borders from the SVD of A (fold) or A^2 + kappa I (Hopf): singular vectors of the smallest values."""
    n = A.shape[0]
    M = np.empty((n, n))
    _critical_matrix(kind, A, kappa, M)
    for i in range(n):
        for j in range(n):
            if not np.isfinite(M[i, j]):
                return False
    U, sv, Vh = np.linalg.svd(M)
    nb = 1 if kind == KIND_FOLD else 2
    for j in range(nb):
        for i in range(n):
            Bb[i, j] = U[i, n - 1 - j]
            Cb[i, j] = Vh[n - 1 - j, i]
    return True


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
