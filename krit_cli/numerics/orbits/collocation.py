"""Continuation of periodic orbits by orthogonal collocation with condensation of parameters.

Discretisation (de Boor & Swartz, SIAM J. Numer. Anal. 10, 1973; AUTO: Doedel, Keller &
Kernevez, IJBC 1, 1991). Time is scaled to [0, 1], x' = T f(x, p). The mesh
0 = t_0 < ... < t_N = 1 has N (NTST) intervals; on interval j the solution is the degree-m
(m = NCOL) polynomial through m + 1 equally spaced nodes, the last node of interval j being
the first of interval j + 1 (continuity). Unknowns: the N m + 1 node values (N m + 1, n),
the period T and the parameter p. Equations:

* collocation at the m Gauss-Legendre points of every interval, sum_i l_i'(z) x_i / h_j
  - T f(x(z), p) = 0;
* periodicity x(1) - x(0) = 0;
* integral phase condition int_0^1 <x(t), x_prev'(t)> dt = 0 against the previous orbit;
* pseudo-arclength int_0^1 <x - x_0, x_0'> dt + (p - p_0) p_0' - ds = 0 (T is not in the
  arclength norm, as in AUTO).

Linear solves (each Newton iteration, with the tangent as a second right-hand side):

1. per interval, Gaussian elimination with partial pivoting of the m - 1 interior node
   blocks (condensation of parameters), also applied to the two bordering rows;
2. a stable sweep over the reduced almost-block-diagonal system A_j X_j + B_j X_{j+1} +
   C_j (T, p) = r_j that eliminates X_1 .. X_{N-1} pairwise with row pivoting (AUTO's
   REDUCE), leaving rows P_0 X_0 + P_N X_N + ... ;
3. a dense (2n + 2) system in X_0, X_N, T, p; back-substitution.

Cost is linear in N. The rows P_0 X_0 + P_N X_N = 0 left by the sweep give the monodromy
matrix M = -P_N^{-1} P_0 of the collocation system (Fairgrieve & Jepson, SIAM J. Numer.
Anal. 28, 1991), whose eigenvalues are the Floquet multipliers.

Mesh adaptation equidistributes |x^(m+1)|^(1/(m+1)) estimated from the jumps of the
piecewise-constant x^(m) (Russell & Christiansen, SIAM J. Numer. Anal. 15, 1978).
"""

import functools
import math

import numpy as np
from numba import njit, types

from ..core.derivatives import FD_STEP, jacobian
from .floquet import multipliers_of, ns_test, pd_test, trivial_index
from ..core.signatures import C128_2D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE

F64_3D = types.float64[:, :, ::1]

# --- status codes returned by the kernel (mirrored by orbits.OrbitStatus) ---------------
ST_RANGE = 0
ST_MAX_POINTS = 1
ST_STEP_TOO_SMALL = 3
ST_START_FAILED = 4
ST_NONFINITE = 5
ST_HOMOCLINIC = 6
ST_SHRANK = 7

# --- special point kinds -----------------------------------------------------------------
SP_LPC = 1
SP_PD = 2
SP_NS = 3
SP_BPC = 4

# --- layout of the settings vector passed to the kernel ----------------------------------
S_DS, S_DS_MIN, S_DS_MAX, S_TOL, S_MAXIT, S_MAXP, S_PMIN, S_PMAX = 0, 1, 2, 3, 4, 5, 6, 7
S_TMAX, S_ADAPT, S_FLQ_TOL, S_DET_LPC, S_DET_PD, S_DET_NS, S_DET_BPC = 8, 9, 10, 11, 12, 13, 14
S_GROWTH, S_AMP_MIN, S_LOC_TOL, S_LOC_MAXIT, S_HOM_WIN, S_PWEIGHT, S_FAST_IT = 15, 16, 17, 18, 19, 20, 21
S_CHORD, S_LAG, S_CHORD_TARGET, S_RETRY, S_FACT_COST, S_QUAD = 22, 23, 24, 25, 26, 27
N_SETTINGS = 28

# --- layout of the integer info vector ---------------------------------------------------
I_NPTS, I_STATUS, I_NSP, I_NFAIL, I_NUNLAB, I_NADAPT, I_HOMKIND, I_NEWTON_START = 0, 1, 2, 3, 4, 5, 6, 7
I_NFACT, I_NCHORD = 8, 9  # Jacobian factorizations and chord iterations over the whole run
N_INFO = 10

FWD_STEP = math.sqrt(np.finfo(np.float64).eps)  # forward-difference step of df/dp in continuation steps
NRHS = 2  # right-hand sides in every solve: Newton update and tangent
#: chord iterations stop, and full Newton finishes, once updates are <= CHORD_FINISH * 1e-6
#: (1 + max|u|), the size below which the quadratic acceptance of a Newton update applies
CHORD_FINISH = 1.0


@functools.lru_cache(maxsize=None)
def _collocation_matrices_cached(ncol: int):
    out = _collocation_matrices(ncol)
    for a in out:
        a.setflags(write=False)
    return out


def collocation_matrices(ncol: int):
    """Gauss points, weights, Lagrange basis L, its derivative D, m-th derivative constants
    (copies of a per-NCOL cache; see :func:`_collocation_matrices`)."""
    return tuple(a.copy() for a in _collocation_matrices_cached(int(ncol)))


def _collocation_matrices(ncol: int):
    """Gauss points z (m,), weights w (m,) on [0, 1], the Lagrange basis on m + 1 equally
    spaced nodes at the Gauss points L[k, i] = l_i(z_k), its derivative D[k, i] = l_i'(z_k),
    and the constants c_i = l_i^(m) of the m-th derivative."""
    if not 1 <= ncol <= 7:
        raise ValueError(f"ncol must be in 1..7, got {ncol}")
    zg, wg = np.polynomial.legendre.leggauss(ncol)
    z = 0.5 * (zg + 1.0)
    w = 0.5 * wg
    s = np.linspace(0.0, 1.0, ncol + 1)
    m1 = ncol + 1
    L = np.empty((ncol, m1))
    D = np.empty((ncol, m1))
    c = np.empty(m1)
    for i in range(m1):
        others = [s[q] for q in range(m1) if q != i]
        denom = np.prod([s[i] - o for o in others])
        c[i] = math.factorial(ncol) / denom
        for k in range(ncol):
            L[k, i] = np.prod([z[k] - o for o in others]) / denom
            acc = 0.0
            for a in range(len(others)):
                acc += np.prod([z[k] - others[b] for b in range(len(others)) if b != a])
            D[k, i] = acc / denom
    return z, w, L, D, c


# =========================================================================================
# Linear algebra kernels
# =========================================================================================


@njit(cache=True)
def _eliminate(W, r0, nr, c0, nc, piv_out):
    """Gaussian elimination with partial pivoting of columns c0..c0+nc-1 over rows
    r0..r0+nr-1 of ``W`` (applied to all columns). Afterwards rows r0..r0+nc-1 are upper
    triangular in those columns; below the diagonal those columns hold the multipliers
    (LAPACK getrf convention: whole rows are swapped) and ``piv_out[q]`` the pivot row of
    step q, so that :func:`_replay` can apply the same elimination to a new right-hand
    side. Returns the sign of the product of pivots times the permutation sign, or 0 for an
    exactly singular block."""
    ncols = W.shape[1]
    sign = 1
    for q in range(nc):
        col = c0 + q
        rq = r0 + q
        piv = rq
        best = abs(W[piv, col])
        for r in range(rq + 1, r0 + nr):
            v = abs(W[r, col])
            if v > best:
                best = v
                piv = r
        if best == 0.0:
            return 0
        piv_out[q] = piv
        if piv != rq:
            sign = -sign
            for cc in range(ncols):
                tmp = W[piv, cc]
                W[piv, cc] = W[rq, cc]
                W[rq, cc] = tmp
        pv = W[rq, col]
        if pv < 0.0:
            sign = -sign
        inv = 1.0 / pv
        for r in range(rq + 1, r0 + nr):
            f = W[r, col] * inv
            if f != 0.0:
                for cc in range(c0):
                    W[r, cc] -= f * W[rq, cc]
                for cc in range(col + 1, ncols):
                    W[r, cc] -= f * W[rq, cc]
            W[r, col] = f
    return sign


@njit(cache=True)
def _replay(W, r0, nr, c0, nc, piv, b):
    """Apply the elimination recorded by :func:`_eliminate` (pivots ``piv``, multipliers
    below the diagonal of columns c0..c0+nc-1 of ``W``) to the vector ``b`` indexed by the
    rows of W: all row swaps, then the unit-lower-triangular forward sweep (as LAPACK getrs)."""
    for q in range(nc):
        rq = r0 + q
        pq = piv[q]
        if pq != rq:
            tmp = b[pq]
            b[pq] = b[rq]
            b[rq] = tmp
    for q in range(nc):
        rq = r0 + q
        bq = b[rq]
        if bq != 0.0:
            col = c0 + q
            for r in range(rq + 1, r0 + nr):
                b[r] -= W[r, col] * bq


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
    return (E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt,
            bUo, ipE, ipW, Fk)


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
def condensed_solve(U, ws, m, backsub=True):
    """Solve the assembled system by condensation (see module docstring).

    Solutions go to ``sol`` (R, N m + 1, n) and ``solg`` (R, 2) (with ``backsub`` False only
    the forward elimination is done: :func:`_back_substitute` then gives either one); the
    monodromy matrix of the collocation system to ``Mon``. Returns the sign of the determinant of the full
    Jacobian (up to a sign fixed by N, m, n) or 0 if singular."""
    n = U.shape[1]
    sign = condense_interior(ws, m, n)
    if sign == 0:
        return 0
    return sign * reduced_solve(U, ws, m, backsub)


@njit(cache=True)
def condense_interior(ws, m, n):
    """Step 1 of :func:`condensed_solve`: eliminate the interior nodes of every interval
    (and, by :func:`_border_interior`, from the two bordering rows)."""
    E = ws[0]
    pivE = ws[11]
    ipE = ws[24]
    N = E.shape[0]
    mn = m * n
    ni = (m - 1) * n
    sign = 1
    if ni > 0:
        for j in range(N):
            Ej = E[j]
            sg = _eliminate(Ej, 0, mn, n, ni, pivE[j])
            if sg == 0:
                return 0
            sign *= sg
            for q in range(ni):
                ipE[j, q] = 1.0 / Ej[q, n + q]
    _border_interior(ws, m, n)
    return sign


@njit(cache=True)
def _border_interior(ws, m, n):
    """Eliminate the interior nodes from the bordering rows (bU, bg, br) with the
    condensed interval rows of E; the multipliers go to fE (for :func:`chord_solve`)."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    R = NRHS
    N = E.shape[0]
    cT = (m + 1) * n
    cr = cT + 2
    ni = (m - 1) * n
    for b in range(2):
        bUf = bU[b].reshape(-1)  # flat (N m + 1) n view: node i, component a at i n + a
        for j in range(N):
            Ej = E[j]
            o = j * m * n
            for q in range(ni):
                c = bUf[o + n + q]
                if c == 0.0:
                    fE[j, b, q] = 0.0
                    continue
                f = c * ipE[j, q]
                fE[j, b, q] = f
                for cc in range(n):
                    bUf[o + cc] -= f * Ej[q, cc]
                for cc in range(n + q, cT):
                    bUf[o + cc] -= f * Ej[q, cc]
                bg[b, 0] -= f * Ej[q, cT]
                bg[b, 1] -= f * Ej[q, cT + 1]
                for r in range(R):
                    br[b, r] -= f * Ej[q, cr + r]


@njit(cache=True)
def _border_sweep(ws, m, n):
    """Eliminate the mesh nodes X_1 .. X_{N-1} from the bordering rows with the sweep rows
    Q; the multipliers go to fW (for :func:`chord_solve`)."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    R = NRHS
    N = E.shape[0]
    for j in range(1, N):
        Qj = Q[j]
        node = j * m
        nxt = (j + 1) * m
        for b in range(2):
            for q in range(n):
                c = bU[b, node, q]
                if c == 0.0:
                    fW[j, b, q] = 0.0
                    continue
                f = c * ipW[j, q]
                fW[j, b, q] = f
                for cc in range(n):
                    bU[b, 0, cc] -= f * Qj[q, cc]
                for cc in range(q, n):
                    bU[b, node, cc] -= f * Qj[q, n + cc]
                for cc in range(n):
                    bU[b, nxt, cc] -= f * Qj[q, 2 * n + cc]
                bg[b, 0] -= f * Qj[q, 3 * n]
                bg[b, 1] -= f * Qj[q, 3 * n + 1]
                for r in range(R):
                    br[b, r] -= f * Qj[q, 3 * n + 2 + r]


@njit(cache=True)
def _final_system(U, ws, m, n):
    """Step 3: the dense (2n + 2) system in X_0, X_N, T, p (carried sweep rows S,
    periodicity, the two condensed bordering rows), factored in place. Returns its sign."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    R = NRHS
    N = E.shape[0]
    nf = 2 * n + 2
    Fm[:, :] = 0.0
    for a in range(n):
        for b in range(2 * n + 2):
            Fm[a, b] = S[a, b]
        for r in range(R):
            Fm[a, nf + r] = S[a, 2 * n + 2 + r]
        # periodicity: X_N - X_0 = -(U_N - U_0)
        Fm[n + a, a] = -1.0
        Fm[n + a, n + a] = 1.0
        Fm[n + a, nf] = -(U[N * m, a] - U[0, a])
    for b in range(2):
        row = 2 * n + b
        for cc in range(n):
            Fm[row, cc] = bU[b, 0, cc]
            Fm[row, n + cc] = bU[b, N * m, cc]
        Fm[row, 2 * n] = bg[b, 0]
        Fm[row, 2 * n + 1] = bg[b, 1]
        for r in range(R):
            Fm[row, nf + r] = br[b, r]
    return _eliminate(Fm, 0, nf, 0, nf, pivF)


@njit(cache=True)
def reborder(U, ws, m, n, pw, tp0):
    """Re-border a factored Jacobian: keep the condensed collocation and periodicity rows
    (Jacobian of an earlier point) and eliminate new bordering rows, those of ``bUo`` (see
    :func:`border_rows`) with the parameter entry pw tp0 of the arclength row, through the
    recorded factors; the tangent right-hand side is e_arclength. Afterwards
    :func:`chord_solve` and the tangent back-substitution solve with the new borders
    (Keller's bordering; AUTO and MATCONT keep the Jacobian of the last Newton iteration in
    the same way). Returns the sign of the new final dense system."""
    bU, bg, br, bUo = ws[1], ws[2], ws[3], ws[23]
    bU[:, :, :] = bUo
    bg[:, :] = 0.0
    bg[1, 1] = pw * tp0
    br[:, :] = 0.0
    br[1, 1] = 1.0
    _border_interior(ws, m, n)
    _border_sweep(ws, m, n)
    return _final_system(U, ws, m, n)


@njit(cache=True)
def reduced_solve(U, ws, m, backsub=True):
    """Steps 2-3 of :func:`condensed_solve`: sweep, final dense system, back-substitution."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    R = NRHS
    N = E.shape[0]
    n = U.shape[1]
    mn = m * n
    cT = (m + 1) * n
    cr = cT + 2
    ni = (m - 1) * n
    sign = 1
    # ---- 2. sweep over the reduced blocks -------------------------------------------------
    # S columns: X_0 [0,n), X_cur [n,2n), g [2n,2n+2), rhs [2n+2, 2n+2+R)
    E0 = E[0]
    for a in range(n):
        ra = ni + a
        for b in range(n):
            S[a, b] = E0[ra, b]
            S[a, n + b] = E0[ra, mn + b]
        S[a, 2 * n] = E0[ra, cT]
        S[a, 2 * n + 1] = E0[ra, cT + 1]
        for r in range(R):
            S[a, 2 * n + 2 + r] = E0[ra, cr + r]
    # W columns: X_0 [0,n), X_j [n,2n), X_{j+1} [2n,3n), g [3n,3n+2), rhs [3n+2, ...)
    for j in range(1, N):
        Ej = E[j]
        for a in range(n):
            for b in range(n):
                W[a, b] = S[a, b]
                W[a, n + b] = S[a, n + b]
                W[a, 2 * n + b] = 0.0
                W[n + a, b] = 0.0
            W[a, 3 * n] = S[a, 2 * n]
            W[a, 3 * n + 1] = S[a, 2 * n + 1]
            for r in range(R):
                W[a, 3 * n + 2 + r] = S[a, 2 * n + 2 + r]
            ra = ni + a
            for b in range(n):
                W[n + a, n + b] = Ej[ra, b]
                W[n + a, 2 * n + b] = Ej[ra, mn + b]
            W[n + a, 3 * n] = Ej[ra, cT]
            W[n + a, 3 * n + 1] = Ej[ra, cT + 1]
            for r in range(R):
                W[n + a, 3 * n + 2 + r] = Ej[ra, cr + r]
        sg = _eliminate(W, 0, 2 * n, n, n, pivW[j])
        if sg == 0:
            return 0
        sign *= sg
        for a in range(n):
            ipW[j, a] = 1.0 / W[a, n + a]
            for q in range(n):
                Lb[j, a, q] = W[n + a, n + q]
        Qj = Q[j]
        for a in range(n):
            for cc in range(W.shape[1]):
                Qj[a, cc] = W[a, cc]
        for a in range(n):
            for b in range(n):
                S[a, b] = W[n + a, b]
                S[a, n + b] = W[n + a, 2 * n + b]
            S[a, 2 * n] = W[n + a, 3 * n]
            S[a, 2 * n + 1] = W[n + a, 3 * n + 1]
            for r in range(R):
                S[a, 2 * n + 2 + r] = W[n + a, 3 * n + 2 + r]
    _border_sweep(ws, m, n)
    # ---- monodromy M = -P_N^{-1} P_0 -------------------------------------------------------
    PP = np.empty((n, 2 * n))
    for a in range(n):
        for b in range(n):
            PP[a, b] = S[a, n + b]
            PP[a, n + b] = -S[a, b]
    if _eliminate(PP, 0, n, 0, n, pivS) == 0:
        Mon[:, :] = np.nan
    else:
        for c in range(n):
            for q in range(n - 1, -1, -1):
                v = PP[q, n + c]
                for cc in range(q + 1, n):
                    v -= PP[q, cc] * Mon[cc, c]
                Mon[q, c] = v / PP[q, q]
    # ---- 3. final dense system in X_0, X_N, T, p --------------------------------------------
    sg = _final_system(U, ws, m, n)
    if sg == 0:
        return 0
    sign *= sg
    if backsub:
        for r in range(R):
            _back_substitute(ws, m, n, r)
    return sign


@njit(cache=True)
def _back_substitute(ws, m, n, r):
    """Right-hand side ``r``: triangular solve of the final dense system, then the mesh
    nodes X_{N-1} .. X_1 (sweep rows Q) and the interior nodes (interval rows E)."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    N = E.shape[0]
    mn = m * n
    cT = (m + 1) * n
    cr = cT + 2
    ni = (m - 1) * n
    nf = 2 * n + 2
    y = vsc
    for q in range(nf - 1, -1, -1):
        v = Fm[q, nf + r]
        for cc in range(q + 1, nf):
            v -= Fm[q, cc] * y[cc]
        y[q] = v / Fm[q, q]
    for a in range(n):
        sol[r, 0, a] = y[a]
        sol[r, N * m, a] = y[n + a]
    solg[r, 0] = y[2 * n]
    solg[r, 1] = y[2 * n + 1]
    # back-substitution of the mesh nodes X_{N-1} .. X_1
    for j in range(N - 1, 0, -1):
        Qj = Q[j]
        node = j * m
        nxt = (j + 1) * m
        for q in range(n - 1, -1, -1):
            v = Qj[q, 3 * n + 2 + r]
            for cc in range(n):
                v -= Qj[q, cc] * sol[r, 0, cc] + Qj[q, 2 * n + cc] * sol[r, nxt, cc]
            v -= Qj[q, 3 * n] * solg[r, 0] + Qj[q, 3 * n + 1] * solg[r, 1]
            for cc in range(q + 1, n):
                v -= Qj[q, n + cc] * sol[r, node, cc]
            sol[r, node, q] = v * ipW[j, q]
    # interior nodes of every interval (flat view: node i, component a at i n + a)
    sf = sol[r].reshape(-1)
    g0 = solg[r, 0]
    g1 = solg[r, 1]
    for j in range(N):
        Ej = E[j]
        o = j * m * n
        for q in range(ni - 1, -1, -1):
            v = Ej[q, cr + r] - Ej[q, cT] * g0 - Ej[q, cT + 1] * g1
            for cc in range(n):
                v -= Ej[q, cc] * sf[o + cc] + Ej[q, mn + cc] * sf[o + mn + cc]
            for cc in range(q + 1, ni):
                v -= Ej[q, n + cc] * sf[o + n + cc]
            sf[o + n + q] = v * ipE[j, q]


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


@njit(cache=True)
def chord_solve(U, ws, m):
    """Chord (modified Newton) step: solve J0 du = -F for the residual left by
    :func:`residual`, with J0 the Jacobian last factored by :func:`condensed_solve`, by
    replaying its recorded eliminations (interior condensation, sweep, final dense system)
    on the new right-hand side and back-substituting. The update goes to sol[0], solg[0];
    the tangent (sol[1]) and the monodromy are left as they were."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    N = E.shape[0]
    n = U.shape[1]
    mn = m * n
    cT = (m + 1) * n
    cr = cT + 2
    ni = (m - 1) * n
    nf = 2 * n + 2
    g0 = brr[nf - 2]
    g1 = brr[nf - 1]
    # 1. interior condensation of every interval
    b = bsc
    for j in range(N):
        Ej = E[j]
        for q in range(mn):
            b[q] = Fres[j, q]
        if ni > 0:
            _replay(Ej, 0, mn, n, ni, pivE[j], b)
        for q in range(mn):
            Ej[q, cr] = b[q]
        for q in range(ni):
            g0 -= fE[j, 0, q] * b[q]
            g1 -= fE[j, 1, q] * b[q]
    # 2. sweep; the carried rows' right-hand side lives in brr[0:n]
    E0 = E[0]
    for a in range(n):
        brr[a] = E0[ni + a, cr]
    v = bsc
    for j in range(1, N):
        Ej = E[j]
        Qj = Q[j]
        for a in range(n):
            v[a] = brr[a]
            v[n + a] = Ej[ni + a, cr]
        pj = pivW[j]
        for q in range(n):
            pq = pj[q]
            if pq != q:
                tmp = v[pq]
                v[pq] = v[q]
                v[q] = tmp
        for q in range(n):
            vq = v[q]
            if vq != 0.0:
                for r in range(q + 1, n):
                    v[r] -= Qj[r, n + q] * vq
                for a in range(n):
                    v[n + a] -= Lb[j, a, q] * vq
        for a in range(n):
            Qj[a, 3 * n + 2] = v[a]
            brr[a] = v[n + a]
        for q in range(n):
            g0 -= fW[j, 0, q] * v[q]
            g1 -= fW[j, 1, q] * v[q]
    # 3. final dense system
    for a in range(n):
        brr[n + a] = -(U[N * m, a] - U[0, a])
    brr[2 * n] = g0
    brr[2 * n + 1] = g1
    _replay(Fm, 0, nf, 0, nf, pivF, brr)
    for q in range(nf):
        Fm[q, nf] = brr[q]
    _back_substitute(ws, m, n, 0)


# =========================================================================================
# Newton corrector
# =========================================================================================


@njit(cache=True)
def _newton_equivalent(it, du0, du1, small, maxit):
    """Full-Newton iteration count predicted from the first two updates du0 (Newton) and
    du1 (the first chord update, ~ the second Newton update): with the contraction
    theta = du1 / du0, quadratic convergence gives du_k = du0 theta^(2^k - 1) (Kantorovich;
    Deuflhard, *Newton Methods for Nonlinear Problems*, 2004, sec. 2.1), and Newton is
    accepted at iteration k once du_{k-1} <= ``small`` (the criterion of :func:`correct`)."""
    if it <= 1 or not (du0 > 0.0):
        return it
    theta = du1 / du0
    d = du0
    k = 1
    e = 1
    while d > small and k < maxit:
        e *= 2
        d = du0 * theta ** (e - 1)
        k += 1
    return k


@njit(cache=True)
def _unit_tangent(mesh, sol, solg, L, w, m, pw, tU_new, tTp_new):
    """Tangent from the second right-hand side, normalised in the arclength norm; False if
    its norm is zero or not finite."""
    Nm1 = tU_new.shape[0]
    n = tU_new.shape[1]
    for r in range(Nm1):
        for a in range(n):
            tU_new[r, a] = sol[1, r, a]
    nrm = math.sqrt(_l2dot(mesh, tU_new, tU_new, L, w, m) + pw * solg[1, 1] ** 2)
    if not (nrm > 0.0) or not np.isfinite(nrm):
        return False
    for r in range(Nm1):
        for a in range(n):
            tU_new[r, a] /= nrm
    tTp_new[0] = solg[1, 0] / nrm
    tTp_new[1] = solg[1, 1] / nrm
    return True


@njit(cache=True)
def _apply_update(U, Tp, p, kpar, sol, solg):
    """Add the solved Newton/chord update (sol[0] for the profile, solg[0] = (dT, dp)) to
    (U, T = Tp[0], p[kpar]); returns its max norm."""
    du = 0.0
    for r in range(U.shape[0]):
        for a in range(U.shape[1]):
            d = sol[0, r, a]
            U[r, a] += d
            if abs(d) > du:
                du = abs(d)
    Tp[0] += solg[0, 0]
    p[kpar] += solg[0, 1]
    return max(du, abs(solg[0, 0]), abs(solg[0, 1]))


@njit(cache=True)
def correct(rhs, jac, has_jac, mesh, U, Tp, p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w,
            ws, tol, maxit, tU_new, tTp_new, chord=0.0):
    """Newton on the collocation system from the guess (U, T = Tp[0], p). On success the
    unit tangent at the solution goes to (tU_new, tTp_new[0] = dT, tTp_new[1] = dp) and the
    monodromy to ws Mon. Returns (number of updates or -1 on failure, det sign, estimated
    number of full Newton iterations for the step-size control).

    Acceptance (unchanged from plain Newton), right after a full Newton update: a tiny
    residual (<= 1e-3 tol (1 + T)), a tiny update (<= 10 tol (1 + max|u|)) or a residual
    <= tol (1 + T) with an update <= 1e-6 (1 + max|u|), whose quadratic convergence leaves
    an error ~ du^2.

    ``chord`` > 0 (modified Newton): after the first full iteration, chord iterations reuse
    the factored Jacobian (:func:`residual` + :func:`chord_solve`) while each update shrinks
    by at least the factor ``chord``, else the solve goes on as plain Newton; they count 1/2
    towards ``maxit``. A chord update is linearly convergent, so it cannot use the
    quadratic acceptance: once chord updates are <= CHORD_FINISH 1e-6 (1 + max|u|) the
    iteration finishes with full Newton updates, accepted by the unchanged criteria. The
    accepted point is always factored itself, so the tangent, the monodromy matrix and the
    determinant sign are exactly those of plain Newton. The third value is
    :func:`_newton_equivalent`; for plain Newton, the number of updates."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    m = L.shape[0]
    Nm1 = U.shape[0]
    n = U.shape[1]
    last_du = np.inf
    umax = 0.0
    for r in range(Nm1):
        for a in range(n):
            umax = max(umax, abs(U[r, a]))
    umax = max(umax, abs(Tp[0]), abs(p[kpar]))
    small = 1e-6 * (1.0 + umax)
    use_chord = chord > 0.0
    full = True
    last_fresh = True  # the last update was a full Newton one
    sgn = 0
    work = 0.0
    it = 0
    du0 = 0.0
    du1 = 0.0
    while True:
        if full:
            res = assemble(rhs, jac, has_jac, mesh, U, Tp[0], p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w,
                           ws)
            if not np.isfinite(res):
                return -1, 0, -1
            sgn = condensed_solve(U, ws, m, False)
            cnt[0] += 1
            if sgn == 0:
                return -1, 0, -1
        else:
            res = residual(rhs, mesh, U, Tp[0], p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w, ws)
            if not np.isfinite(res):
                return -1, 0, -1
        scale = 1.0 + abs(Tp[0])
        tiny_res = res <= 1e-3 * tol * scale
        tiny_du = last_du <= 10.0 * tol * (1.0 + umax)
        quad = res <= tol * scale and last_du <= small
        # (only right after a full Newton update, as in plain Newton: after a chord update
        # the remaining error is ~ contraction x update, not ~ update^2)
        if it > 0 and last_fresh and (tiny_res or tiny_du or quad):
            if not full:
                # accepted from its residual: factor the Jacobian of this point for the
                # tangent, the monodromy matrix and the determinant sign
                full = True
                continue
            _back_substitute(ws, m, n, 1)  # the tangent (the update is not needed)
            if not _unit_tangent(mesh, sol, solg, L, w, m, pw, tU_new, tTp_new):
                return -1, 0, -1
            keq = _newton_equivalent(it, du0, du1, small, maxit) if chord > 0.0 else it
            return it, sgn, keq
        if not full and not last_fresh and (last_du <= CHORD_FINISH * small or tiny_res):
            # chord iterations got within the quadratic range: finish with full Newton
            full = True
            continue
        if not full:
            chord_solve(U, ws, m)
            cnt[1] += 1
        else:
            _back_substitute(ws, m, n, 0)  # the Newton update (the tangent is not needed)
        if work >= maxit:
            break
        fresh = full
        du = _apply_update(U, Tp, p, kpar, sol, solg)
        if not np.isfinite(du):
            return -1, 0, -1
        if it > 2 and du > 2.0 * last_du:
            return -1, 0, -1  # diverging
        work += 1.0 if fresh else 0.5
        if it == 0:
            du0 = du
        elif it == 1:
            du1 = du
        it += 1
        last_fresh = fresh
        # chord next, unless contraction is too slow or the chord updates are small enough
        # to finish with full Newton (see above)
        if use_chord and not fresh and du > chord * last_du:
            use_chord = False  # slow contraction: plain Newton for the rest of this solve
        full = not use_chord or (not fresh and du <= CHORD_FINISH * small)
        last_du = du
    return -1, 0, -1


@njit(cache=True)
def correct_step(rhs, jac, has_jac, mesh, U, Tp, p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w,
                 ws, tol, maxit, tU_new, tTp_new, chord, lagged, target, fact_cost):
    """Corrector of a continuation step: (modified) Newton on the collocation system from
    the predictor (U, T = Tp[0], p); returns like :func:`correct`.

    ``lagged``: ``ws`` holds the factored Jacobian of the previous step's last Newton
    iteration; it is re-bordered with this step's phase and arclength rows
    (:func:`reborder`) and the iteration starts with chord updates from it, so that a step
    whose predictor is good costs one factorization. Otherwise the first update is a Newton
    update at the predictor. Chord updates go on while they shrink by at least ``chord``;
    slower contraction refactors at the current iterate (a lagged Jacobian) or switches to
    plain Newton (a Jacobian of this step). Once chord updates are <= CHORD_FINISH 1e-6
    (1 + max|u|) a Newton update finishes. Acceptance (the criteria of :func:`correct`) is
    tested on the residual at the point reached by a Newton update; that point is accepted
    with the tangent, monodromy matrix and determinant sign of the factorization which gave
    the update, taken at the iterate before it, at most 1e-6 (1 + max|u|) away (AUTO does
    the same with its last Newton iteration). ``chord`` = 0: plain Newton, one
    factorization per update."""
    E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
    m = L.shape[0]
    Nm1 = U.shape[0]
    n = U.shape[1]
    umax = 0.0
    for r in range(Nm1):
        for a in range(n):
            umax = max(umax, abs(U[r, a]))
    umax = max(umax, abs(Tp[0]), abs(p[kpar]))
    small = 1e-6 * (1.0 + umax)
    use_chord = chord > 0.0
    res = np.inf
    have_f = False  # the last residual() was at the current iterate
    border_rows(mesh, Uprev, tU0, L, D, w, bUo)  # the same for every iterate of the step
    d_fact = np.inf  # distance of the factorization point from the solution (~ its Newton update)
    if lagged and use_chord:
        # the lagged factorization is at the previous point, ~ the predictor displacement away
        d_fact = abs(p[kpar] - p0)
        for r in range(Nm1):
            for a in range(n):
                d_fact = max(d_fact, abs(U[r, a] - Uprev[r, a]))
        if reborder(U, ws, m, n, pw, tp0) == 0:
            lagged = False
        else:
            res = residual(rhs, mesh, U, Tp[0], p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w, ws)
            have_f = True
    else:
        lagged = False
    need = not lagged  # factor before the next update
    fresh = False  # the factorization in ws is of an iterate of this step
    fact_here = False  # ... of the current iterate
    sgn = 0
    work = 0.0
    it = 0
    du0 = 0.0
    du1 = 0.0
    last_du = np.inf
    last_newton = False
    est = np.inf
    while True:
        if not need and not np.isfinite(res):
            return -1, 0, -1
        scale = 1.0 + abs(Tp[0])
        tiny_res = res <= 1e-3 * tol * scale
        if it > 0 and last_newton:
            tiny_du = last_du <= 10.0 * tol * (1.0 + umax)
            quad = res <= tol * scale and last_du <= small
            if tiny_res or tiny_du or quad:
                if last_du > 10.0 * target * (1.0 + umax):
                    # the factorization is too far from the accepted point for its Floquet
                    # multipliers: factor here (as plain Newton always did)
                    res = assemble(rhs, jac, has_jac, mesh, U, Tp[0], p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L,
                                   D, w, ws, have_f, True, False)
                    sgn = condensed_solve(U, ws, m, False)
                    cnt[0] += 1
                    if sgn == 0 or not np.isfinite(res):
                        return -1, 0, -1
                _back_substitute(ws, m, n, 1)  # tangent of the factorization that gave the update
                if not _unit_tangent(mesh, sol, solg, L, w, m, pw, tU_new, tTp_new):
                    return -1, 0, -1
                keq = _newton_equivalent(it, du0, du1, small, maxit) if chord > 0.0 else it
                return it, sgn, keq
        if it > 0 and not last_newton and (est <= target * (1.0 + umax) or tiny_res):
            need = True  # chord iterations converged: a Newton update finishes
        if need:
            res = assemble(rhs, jac, has_jac, mesh, U, Tp[0], p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w,
                           ws, have_f, True, False)
            if not np.isfinite(res):
                return -1, 0, -1
            sgn = condensed_solve(U, ws, m, False)
            cnt[0] += 1
            if sgn == 0:
                return -1, 0, -1
            need = False
            fresh = True
            fact_here = True
        if fact_here:
            _back_substitute(ws, m, n, 0)  # Newton update
        else:
            chord_solve(U, ws, m)
            cnt[1] += 1
        if work >= maxit:
            break
        newton = fact_here
        du = _apply_update(U, Tp, p, kpar, sol, solg)
        if not np.isfinite(du):
            return -1, 0, -1
        if it > 2 and du > 2.0 * last_du:
            return -1, 0, -1  # diverging
        work += 1.0 if newton else 0.5
        if it == 0:
            du0 = du
        elif it == 1:
            du1 = du
        it += 1
        theta = du / last_du if not newton and last_du > 0.0 else 1.0
        est = theta / (1.0 - theta) * du if theta < 1.0 else np.inf
        if newton:
            d_fact = du
        if use_chord and not newton and du > chord * last_du:
            # slow contraction: a Jacobian of an earlier step is refreshed; with one of this
            # step, plain Newton for the rest of the solve
            if fresh:
                use_chord = False
            need = True
        elif use_chord and not newton and est > target * (1.0 + umax):
            # refactor here if that is predicted cheaper: chord contraction is ~ K |u_fact - u*|,
            # so a Jacobian at this iterate (error ~ est) contracts by theta est / d_fact,
            # and its Newton update leaves an error ~ that contraction times est
            tgt = target * (1.0 + umax)
            k_chord = math.log(tgt / est) / math.log(theta) if theta > 0.0 else 0.0
            th_new = theta * est / d_fact
            e_new = th_new * est
            k_new = 0.0
            if e_new > tgt and th_new > 0.0:
                k_new = math.log(tgt / e_new) / math.log(th_new)
            if fact_cost + k_new < k_chord:
                need = True
        if not use_chord:
            need = True
        last_du = du
        last_newton = newton
        fact_here = False
        if need and not newton:
            have_f = False  # the factorization that follows computes the residual
        elif newton and du <= 10.0 * tol * (1.0 + umax):
            # accepted at the top of the loop as a tiny Newton update whatever the residual
            have_f = False
            res = 0.0
        else:
            res = residual(rhs, mesh, U, Tp[0], p, kpar, Uprev, U0, tU0, p0, tp0, ds, pw, L, D, w, ws)
            have_f = True
    return -1, 0, -1


# =========================================================================================
# Mesh adaptation and interpolation
# =========================================================================================


@njit(cache=True)
def _lagrange_into(s, m, out):
    """Values l_i(s), i = 0..m, of the Lagrange basis on m + 1 equally spaced nodes in [0, 1]."""
    for i in range(m + 1):
        si = i / m
        v = 1.0
        for q in range(m + 1):
            if q != i:
                v *= (s - q / m) / (si - q / m)
        out[i] = v


@njit(cache=True)
def lagrange_eval(s, m):
    """Values l_i(s), i = 0..m, of the Lagrange basis on m + 1 equally spaced nodes in [0, 1]."""
    out = np.empty(m + 1)
    _lagrange_into(s, m, out)
    return out


@njit(cache=True)
def interpolate_profile(mesh, U, m, t_new, out):
    """Evaluate the collocation polynomial (mesh, U) at the normalized times ``t_new``."""
    N = mesh.shape[0] - 1
    n = U.shape[1]
    lv = np.empty(m + 1)
    j = 0
    for q in range(t_new.shape[0]):
        t = t_new[q]
        t = t - math.floor(t) if (t < 0.0 or t > 1.0) else t
        if t < mesh[j]:
            j = 0
        while j < N - 1 and t > mesh[j + 1]:
            j += 1
        h = mesh[j + 1] - mesh[j]
        _lagrange_into((t - mesh[j]) / h, m, lv)
        for a in range(n):
            v = 0.0
            for i in range(m + 1):
                v += lv[i] * U[j * m + i, a]
            out[q, a] = v


@njit(cache=True)
def node_times(mesh, m):
    """Normalized times of the N m + 1 collocation nodes."""
    N = mesh.shape[0] - 1
    t = np.empty(N * m + 1)
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        for i in range(m):
            t[j * m + i] = mesh[j] + h * i / m
    t[N * m] = mesh[N]
    return t


@njit(cache=True)
def adapted_mesh(mesh, U, cm):
    """New mesh (same N) equidistributing |x^(m+1)|^(1/(m+1)) (Russell & Christiansen 1978).

    x^(m) is constant on each interval (c_i / h^m weights of the nodes); x^(m+1) at the
    mesh points is estimated from its jumps, periodically wrapped."""
    N = mesh.shape[0] - 1
    n = U.shape[1]
    m = cm.shape[0] - 1
    dm = np.empty((N, n))
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        for a in range(n):
            v = 0.0
            for i in range(m + 1):
                v += cm[i] * U[j * m + i, a]
            dm[j, a] = v / h ** m
    # (m+1)-th derivative at mesh point j (between intervals j-1 and j), periodic
    dens = np.empty(N)
    dp1 = np.empty(N)
    for j in range(N):
        jm = j - 1 if j > 0 else N - 1
        hl = mesh[jm + 1] - mesh[jm]
        hr = mesh[j + 1] - mesh[j]
        v = 0.0
        for a in range(n):
            v = max(v, abs(dm[j, a] - dm[jm, a]) / (0.5 * (hl + hr)))
        dp1[j] = v
    mean = 0.0
    for j in range(N):
        jn = j + 1 if j < N - 1 else 0
        dens[j] = (0.5 * (dp1[j] + dp1[jn])) ** (1.0 / (m + 1))
        mean += dens[j] * (mesh[j + 1] - mesh[j])
    floor = 0.05 * mean if mean > 0.0 else 1.0
    cum = np.zeros(N + 1)
    for j in range(N):
        cum[j + 1] = cum[j] + max(dens[j], floor) * (mesh[j + 1] - mesh[j])
    new = np.empty(N + 1)
    new[0] = 0.0
    new[N] = 1.0
    j = 0
    for q in range(1, N):
        target = cum[N] * q / N
        while cum[j + 1] < target:
            j += 1
        frac = (target - cum[j]) / (cum[j + 1] - cum[j])
        new[q] = mesh[j] + frac * (mesh[j + 1] - mesh[j])
    return new


@njit(cache=True)
def _remesh(mesh, newmesh, A, m):
    """Values of profile A (on mesh) at the nodes of newmesh."""
    tn = node_times(newmesh, m)
    out = np.empty_like(A)
    interpolate_profile(mesh, A, m, tn, out)
    return out


# =========================================================================================
# Continuation kernel
# =========================================================================================


@njit(cache=True)
def _amplitude(U):
    amp = 0.0
    for a in range(U.shape[1]):
        lo = np.inf
        hi = -np.inf
        for r in range(U.shape[0]):
            lo = min(lo, U[r, a])
            hi = max(hi, U[r, a])
        amp = max(amp, hi - lo)
    return amp


@njit(cache=True)
def _test_value(kind, mu, itriv, tp, sgn):
    if kind == SP_LPC:
        return tp
    if kind == SP_PD:
        return pd_test(mu)
    if kind == SP_NS:
        v, npairs = ns_test(mu)
        return v
    return float(sgn)


@njit(cache=True)
def _locate(kind, rhs, jac, has_jac, mesh, Ua, Ta, pa, kpar, tUa, tTa, tpa, ga, s_hi, g_hi, pw, L, D, w, ws,
            tol, maxit, loc_tol, loc_maxit, U_out, tU_out, tTp_out, p_out):
    """Locate a zero of a test function between the orbit a (s = 0) and s = s_hi along the
    tangent of a: Illinois regula falsi (bisection for the sign-valued BPC test).
    Returns (located, T, s) and leaves the orbit in U_out, p_out."""
    n = Ua.shape[1]
    s_lo = 0.0
    g_lo = ga
    Tp = np.empty(1)
    side = 0
    located = False
    sgood = -1.0
    Tgood = 0.0
    for it in range(loc_maxit):
        if kind == SP_BPC:
            s = 0.5 * (s_lo + s_hi)
        else:
            s = s_hi - g_hi * (s_hi - s_lo) / (g_hi - g_lo)
            if not (s > min(s_lo, s_hi) and s < max(s_lo, s_hi)):
                s = 0.5 * (s_lo + s_hi)
        for r in range(Ua.shape[0]):
            for a in range(n):
                U_out[r, a] = Ua[r, a] + s * tUa[r, a]
        Tp[0] = Ta + s * tTa
        p_out[:] = pa
        p_out[kpar] = pa[kpar] + s * tpa
        iters, sgn, iters_eq = correct(rhs, jac, has_jac, mesh, U_out, Tp, p_out, kpar, Ua, Ua, tUa, pa[kpar], tpa, s, pw,
                             L, D, w, ws, tol, maxit, tU_out, tTp_out)
        if iters < 0:
            sgood = -1.0
            located = False
            break
        E, bU, bg, br, Q, S, W, Fm, sol, solg, Mon, pivE, fE, pivW, Lb, fW, pivF, Fres, brr, vsc, bsc, pivS, cnt, bUo, ipE, ipW, Fk = ws
        mu = multipliers_of(Mon)
        it_ = trivial_index(mu)
        g = _test_value(kind, mu, it_, tTp_out[1], sgn)
        sgood = s
        Tgood = Tp[0]
        if abs(s_hi - s_lo) <= loc_tol * (abs(s_hi) + 1e-300) or g == 0.0:
            located = True
            break
        if (g > 0.0) == (g_lo > 0.0):
            s_lo = s
            g_lo = g
            if side == -1 and kind != SP_BPC:
                g_hi *= 0.5
            side = -1
        else:
            s_hi = s
            g_hi = g
            if side == 1 and kind != SP_BPC:
                g_lo *= 0.5
            side = 1
        if kind != SP_BPC and abs(g) < 1e-13:
            located = True
            break
    return located, Tgood, sgood


@njit(
    types.void(
        RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, types.int64,  # rhs, jac, has_jac, p, kpar
        F64_2D, F64_2D, F64_1D, F64_1D,  # L, D, w, cm
        F64_1D, F64_2D, types.float64, F64_2D, types.float64, types.float64,  # mesh, U, T, tU, tT, tp
        F64_1D,  # settings
        F64_2D, F64_3D, F64_1D, F64_1D, C128_2D, F64_1D, F64_1D, I64_1D, F64_1D,  # point outputs
        I64_1D, I64_1D, F64_1D, F64_1D, C128_2D, I64_1D, F64_3D, F64_2D, F64_1D,  # special outputs
        I64_1D,  # info
    ),
    cache=True,
)
def continue_kernel(rhs, jac, has_jac, p_in, kpar, L, D, w, cm, mesh_in, U_in, T_in, tU_in, tT_in, tp_in, sett,
                    o_mesh, o_U, o_T, o_p, o_mu, o_triv, o_tp, o_iter, o_ds,
                    sp_kind, sp_index, sp_param, sp_T, sp_mu, sp_located, sp_U, sp_mesh, sp_test,
                    info):
    """Pseudo-arclength continuation of a periodic orbit family from the guess (mesh, U, T, p)
    with initial direction (tU, tT, tp); everything in numba (see module docstring).

    The first point is the guess corrected with the arclength condition <u - u_guess,
    tau> = 0, so a small-amplitude guess from a Hopf point with tau along the Hopf
    eigenvector fixes the amplitude and solves for T and p."""
    m = L.shape[0]
    n = U_in.shape[1]
    N = mesh_in.shape[0] - 1
    Nm1 = N * m + 1
    ds = sett[S_DS]
    ds_min = sett[S_DS_MIN]
    ds_max = sett[S_DS_MAX]
    tol = sett[S_TOL]
    maxit = int(sett[S_MAXIT])
    maxp = int(sett[S_MAXP])
    pmin = sett[S_PMIN]
    pmax = sett[S_PMAX]
    Tmax = sett[S_TMAX]
    adapt_every = int(sett[S_ADAPT])
    flq_tol = sett[S_FLQ_TOL]
    det_lpc = sett[S_DET_LPC] > 0.0
    det_pd = sett[S_DET_PD] > 0.0
    det_ns = sett[S_DET_NS] > 0.0
    det_bpc = sett[S_DET_BPC] > 0.0
    growth = sett[S_GROWTH]
    amp_min = sett[S_AMP_MIN]
    loc_tol = sett[S_LOC_TOL]
    loc_maxit = int(sett[S_LOC_MAXIT])
    hom_win = int(sett[S_HOM_WIN])
    pw = sett[S_PWEIGHT]
    fast_it = int(sett[S_FAST_IT])
    chord = sett[S_CHORD]
    lag = sett[S_LAG] > 0.0
    retry_plain = sett[S_RETRY] > 0.0
    quad_pred = sett[S_QUAD] > 0.0
    fact_cost = sett[S_FACT_COST] if sett[S_FACT_COST] > 0.0 else 4.0 + 0.3 * n
    chord_target = sett[S_CHORD_TARGET]
    max_sp = sp_kind.shape[0]

    ws = alloc_workspace(N, m, n)
    Mon = ws[10]
    mesh = mesh_in.copy()
    U = U_in.copy()
    p = p_in.copy()
    Tp = np.empty(1)
    Tp[0] = T_in
    tU = tU_in.copy()
    tTp = np.empty(2)
    # normalise the initial direction in the arclength norm
    nrm = math.sqrt(_l2dot(mesh, tU, tU, L, w, m) + pw * tp_in ** 2)
    for r in range(Nm1):
        for a in range(n):
            tU[r, a] /= nrm
    tTp[0] = tT_in / nrm
    tTp[1] = tp_in / nrm
    info[:] = 0

    # ---- start point ----------------------------------------------------------------------
    Uguess = U.copy()
    tUn = np.empty_like(U)
    tTpn = np.empty(2)
    iters = -1
    if chord > 0.0:
        iters, sgn, iters_eq = correct_step(rhs, jac, has_jac, mesh, U, Tp, p, kpar, Uguess, Uguess, tU, p[kpar],
                                            tTp[1], 0.0, pw, L, D, w, ws, tol, maxit + 5, tUn, tTpn, chord, False,
                                            chord_target, fact_cost)
        if iters < 0:
            U[:, :] = Uguess
            p[:] = p_in
            Tp[0] = T_in
    if iters < 0:
        iters, sgn, iters_eq = correct(rhs, jac, has_jac, mesh, U, Tp, p, kpar, Uguess, Uguess, tU, p[kpar], tTp[1],
                                       0.0, pw, L, D, w, ws, tol, maxit + 5, tUn, tTpn)
    if iters < 0:
        info[I_STATUS] = ST_START_FAILED
        return
    info[I_NEWTON_START] = iters
    tU[:, :] = tUn
    tTp[:] = tTpn

    # previous-point storage
    Ua = U.copy()
    tUa = tU.copy()
    pa = p.copy()
    Ta = Tp[0]
    tTa = tTp[0]
    tpa = tTp[1]
    mu = multipliers_of(Mon)
    itv = trivial_index(mu)
    g_lpc = tTp[1]
    g_pd = pd_test(mu)
    g_ns, npairs = ns_test(mu)
    g_bpc = sgn
    triv = abs(mu[itv] - 1.0)

    have_fact = True  # ws holds the factorization of the start's last Newton iteration
    have_b = False  # a previous point for the quadratic predictor
    ds_b = 1.0
    Ub = np.empty_like(U)
    Tb = 0.0
    pb = 0.0
    Ulo = np.empty_like(U)
    tUlo = np.empty_like(U)
    tTplo = np.empty(2)
    plo = np.empty_like(p)

    npts = 0
    nsp = 0
    status = ST_MAX_POINTS
    amps = np.zeros(maxp)
    while True:
        # store the current (accepted) point
        o_mesh[npts, :] = mesh
        o_U[npts, :, :] = U
        o_T[npts] = Tp[0]
        o_p[npts] = p[kpar]
        o_mu[npts, :] = mu
        o_triv[npts] = triv
        o_tp[npts] = tTp[1]
        o_ds[npts] = ds
        npts += 1
        info[I_NPTS] = npts
        # ---- stop conditions --------------------------------------------------------------
        if p[kpar] < pmin or p[kpar] > pmax:
            status = ST_RANGE
            break
        if Tp[0] > Tmax:
            status = ST_HOMOCLINIC
            info[I_HOMKIND] = 1
            break
        amps[npts - 1] = _amplitude(U)
        if amps[npts - 1] < amp_min:
            status = ST_SHRANK
            break
        if npts >= 3 and amps[npts - 2] < amps[npts - 3] and amps[npts - 2] < amps[npts - 1]:
            amax = 0.0
            for q in range(npts):
                amax = max(amax, amps[q])
            if amps[npts - 2] < 0.05 * amax:
                # the family passed through an equilibrium (a Hopf point) and came back:
                # drop the reflected orbit and stop at the smallest one
                npts -= 1
                info[I_NPTS] = npts
                while nsp > 0 and sp_index[nsp - 1] >= npts - 1:
                    nsp -= 1  # test-function crossings of the reflected step are artefacts
                info[I_NSP] = nsp
                status = ST_SHRANK
                break
        if hom_win > 1 and npts > hom_win:
            k0 = npts - 1 - hom_win
            incr = True
            for q in range(k0, npts - 1):
                if o_T[q + 1] <= o_T[q]:
                    incr = False
                    break
            if incr and o_T[npts - 1] > 2.0 * o_T[k0]:
                rel_T = math.log(o_T[npts - 1] / o_T[k0])
                rel_p = abs(o_p[npts - 1] - o_p[k0]) / (abs(o_p[npts - 1]) + 1.0)
                a0 = _amplitude(o_U[k0])
                rel_a = abs(_amplitude(U) - a0) / (a0 + 1e-300)
                if rel_p < 1e-4 * rel_T and rel_a < 0.05:
                    status = ST_HOMOCLINIC
                    info[I_HOMKIND] = 2
                    break
        if npts >= maxp:
            status = ST_MAX_POINTS
            break
        # ---- mesh adaptation --------------------------------------------------------------
        if adapt_every > 0 and npts % adapt_every == 0:
            newmesh = adapted_mesh(mesh, U, cm)
            U = _remesh(mesh, newmesh, U, m)
            tU = _remesh(mesh, newmesh, tU, m)
            mesh[:] = newmesh
            nrm = math.sqrt(_l2dot(mesh, tU, tU, L, w, m) + pw * tTp[1] ** 2)
            tU /= nrm
            tTp /= nrm
            Ua[:, :] = U
            tUa[:, :] = tU
            info[I_NADAPT] += 1
            have_fact = False  # the factored Jacobian is of the old mesh
            # the point before is of the old mesh: the tangent predictor for the next step
            # (re-meshing it too saved ~1% and changed the step sequence near range ends)
            have_b = False
        # ---- predictor-corrector step -----------------------------------------------------
        # quadratic predictor u_a + s t_a + s^2 c through the previous point u_b, which lies
        # at u_a - ds_b t_a + ds_b^2 c (error O(s^3) instead of O(s^2) of the tangent
        # predictor); the corrected point does not depend on it (the arclength hyperplane
        # through u_a normal to t_a fixes it)
        use_quad = quad_pred and have_b
        if use_quad:
            Ub[:, :] = Ua
            Tb = Ta
            pb = pa[kpar]
        Ua[:, :] = U
        tUa[:, :] = tU
        pa[:] = p
        Ta = Tp[0]
        tTa = tTp[0]
        tpa = tTp[1]
        while True:
            c2 = (ds / ds_b) ** 2 if use_quad else 0.0
            for r in range(Nm1):
                for a in range(n):
                    U[r, a] = Ua[r, a] + ds * tUa[r, a]
                    if use_quad:
                        U[r, a] += c2 * (Ub[r, a] - Ua[r, a] + ds_b * tUa[r, a])
            Tp[0] = Ta + ds * tTa + c2 * (Tb - Ta + ds_b * tTa)
            p[:] = pa
            p[kpar] = pa[kpar] + ds * tpa + c2 * (pb - pa[kpar] + ds_b * tpa)
            iters, sgn, iters_eq = correct_step(rhs, jac, has_jac, mesh, U, Tp, p, kpar, Ua, Ua, tUa, pa[kpar], tpa,
                                                ds, pw, L, D, w, ws, tol, maxit, tUn, tTpn, chord,
                                                have_fact and lag, chord_target, fact_cost)
            if iters < 0 and chord > 0.0 and retry_plain:
                # chord iterations failed: retry the same step with plain Newton
                for r in range(Nm1):
                    for a in range(n):
                        U[r, a] = Ua[r, a] + ds * tUa[r, a]
                Tp[0] = Ta + ds * tTa
                p[:] = pa
                p[kpar] = pa[kpar] + ds * tpa
                iters, sgn, iters_eq = correct_step(rhs, jac, has_jac, mesh, U, Tp, p, kpar, Ua, Ua, tUa, pa[kpar],
                                                    tpa, ds, pw, L, D, w, ws, tol, maxit, tUn, tTpn, 0.0, False,
                                                    chord_target, fact_cost)
            have_fact = iters >= 0 and Tp[0] > 0.0  # ws holds the factorization of the last Newton iteration
            if iters >= 0 and Tp[0] > 0.0:
                break
            info[I_NFAIL] += 1
            ds *= 0.5
            if ds < ds_min:
                break
        if iters < 0 or Tp[0] <= 0.0:
            U[:, :] = Ua
            p[:] = pa
            Tp[0] = Ta
            status = ST_STEP_TOO_SMALL
            break
        have_b = True  # Ua now holds the point before the accepted one, ds_b the step between
        ds_b = ds
        tU[:, :] = tUn
        tTp[:] = tTpn
        o_iter[npts] = iters
        mu_new = multipliers_of(Mon)
        itn = trivial_index(mu_new)
        triv_new = abs(mu_new[itn] - 1.0)
        # ---- test functions -----------------------------------------------------------------
        gl = tTp[1]
        gp = pd_test(mu_new)
        gn, npn = ns_test(mu_new)
        gb = sgn
        floquet_ok = triv <= flq_tol and triv_new <= flq_tol
        for kind in range(1, 5):
            hit = False
            g0 = 0.0
            g1 = 0.0
            if kind == SP_LPC and det_lpc and gl * g_lpc < 0.0:
                if floquet_ok:
                    hit = True
                    g0 = g_lpc
                    g1 = gl
                else:
                    info[I_NUNLAB] += 1
            elif kind == SP_PD and det_pd and gp * g_pd < 0.0:
                if floquet_ok:
                    hit = True
                    g0 = g_pd
                    g1 = gp
                else:
                    info[I_NUNLAB] += 1
            elif kind == SP_NS and det_ns and gn * g_ns < 0.0 and npn == npairs and npn > 0:
                if floquet_ok:
                    hit = True
                    g0 = g_ns
                    g1 = gn
                else:
                    info[I_NUNLAB] += 1
            elif kind == SP_BPC and det_bpc and gb * g_bpc < 0 and not (gl * g_lpc < 0.0):
                hit = True
                g0 = float(g_bpc)
                g1 = float(gb)
            if hit and nsp < max_sp:
                located, Tl, sl = _locate(kind, rhs, jac, has_jac, mesh, Ua, Ta, pa, kpar, tUa, tTa, tpa, g0, ds, g1,
                                          pw, L, D, w, ws, tol, maxit, loc_tol, loc_maxit, Ulo, tUlo, tTplo, plo)
                sp_kind[nsp] = kind
                sp_index[nsp] = npts - 1
                sp_mesh[nsp, :] = mesh
                if sl >= 0.0:
                    sp_param[nsp] = plo[kpar]
                    sp_T[nsp] = Tl
                    sp_U[nsp, :, :] = Ulo
                    sp_mu[nsp, :] = multipliers_of(Mon)
                    sp_test[nsp] = sl
                else:
                    sp_param[nsp] = p[kpar]
                    sp_T[nsp] = Tp[0]
                    sp_U[nsp, :, :] = U
                    sp_mu[nsp, :] = mu_new
                    sp_test[nsp] = ds
                sp_located[nsp] = 1 if located else 0
                have_fact = False  # ws was used by the location
                nsp += 1
                info[I_NSP] = nsp
        g_lpc = gl
        g_pd = gp
        g_ns = gn
        npairs = npn
        g_bpc = gb
        mu = mu_new
        triv = triv_new
        # ---- step-size control --------------------------------------------------------------
        if iters_eq <= fast_it:
            ds = min(ds * growth, ds_max)
    info[I_STATUS] = status
    info[I_NFACT] = ws[22][0]
    info[I_NCHORD] = ws[22][1]


@njit(cache=True)
def _eval_point(mesh, U, m, t, a):
    """Component a of the collocation polynomial at normalized time t (no allocation)."""
    N = mesh.shape[0] - 1
    t = t - math.floor(t)
    lo = 0
    hi = N - 1
    while lo < hi:  # bisection for the interval containing t
        mid = (lo + hi + 1) // 2
        if mesh[mid] <= t:
            lo = mid
        else:
            hi = mid - 1
    j = lo
    h = mesh[j + 1] - mesh[j]
    s = (t - mesh[j]) / h
    v = 0.0
    for i in range(m + 1):
        li = 1.0
        for q in range(m + 1):
            if q != i:
                li *= (s * m - q) / (i - q)
        v += li * U[j * m + i, a]
    return v


@njit(cache=True)
def _eval_near(mesh, U, m, t, a, j0, lw):
    """:func:`_eval_point` with the interval searched from ``j0`` (a neighbour of t) and the
    Lagrange weights lw[i] = 1 / prod_{q != i} (i - q) precomputed."""
    N = mesh.shape[0] - 1
    t = t - math.floor(t)
    j = min(max(j0, 0), N - 1)
    while j > 0 and t < mesh[j]:
        j -= 1
    while j < N - 1 and t > mesh[j + 1]:
        j += 1
    sm = (t - mesh[j]) / (mesh[j + 1] - mesh[j]) * m
    v = 0.0
    for i in range(m + 1):
        li = lw[i]
        for q in range(m + 1):
            if q != i:
                li *= sm - q
        v += li * U[j * m + i, a]
    return v


@njit(types.void(F64_1D, F64_2D, types.int64, F64_1D, F64_1D), cache=True)
def profile_extrema(mesh, U, m, lo, hi):
    """Min and max over one period of each component of the collocation polynomial: the
    extreme node, refined by golden-section search over its two neighbouring node gaps."""
    n = U.shape[1]
    tn = node_times(mesh, m)
    nn = tn.shape[0] - 1
    gr = 0.5 * (math.sqrt(5.0) - 1.0)
    lw = np.empty(m + 1)
    for i in range(m + 1):
        d = 1.0
        for q in range(m + 1):
            if q != i:
                d *= i - q
        lw[i] = 1.0 / d
    for a in range(n):
        for sgn in (-1.0, 1.0):
            best = -np.inf
            qb = 0
            for q in range(nn):
                v = sgn * U[q, a]
                if v > best:
                    best = v
                    qb = q
            x0 = tn[qb - 1] - 1.0 if qb == 0 else tn[qb - 1]
            x1 = tn[qb + 1]
            j0 = qb // m
            c = x1 - gr * (x1 - x0)
            d = x0 + gr * (x1 - x0)
            fc = sgn * _eval_near(mesh, U, m, c, a, j0, lw)
            fd = sgn * _eval_near(mesh, U, m, d, a, j0, lw)
            for _ in range(24):  # bracket 0.618^24 ~ 1e-5 of two node gaps: value error ~1e-13 relative
                if fc > fd:
                    x1 = d
                    d = c
                    fd = fc
                    c = x1 - gr * (x1 - x0)
                    fc = sgn * _eval_near(mesh, U, m, c, a, j0, lw)
                else:
                    x0 = c
                    c = d
                    fc = fd
                    d = x0 + gr * (x1 - x0)
                    fd = sgn * _eval_near(mesh, U, m, d, a, j0, lw)
            best = max(best, fc, fd)
            if sgn > 0.0:
                hi[a] = best
            else:
                lo[a] = -best


@njit(
    types.float64(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_2D, types.float64, F64_1D, types.int64,
                  F64_2D, F64_2D, F64_1D, types.int64, types.int64),
    cache=True,
)
def timing_entry(rhs, jac, has_jac, mesh, U, T, p, kpar, L, D, w, mode, reps):
    """For benchmarks: ``reps`` times assemble (mode 0), + interior condensation (mode 1),
    + full condensed solve (mode 2), + Floquet multipliers (mode 3); assemble + solve followed
    by 10 chord residuals (mode 4) or 10 chord iterations, residual + :func:`chord_solve`
    (mode 5). Returns a checksum."""
    m = L.shape[0]
    n = U.shape[1]
    N = mesh.shape[0] - 1
    ws = alloc_workspace(N, m, n)
    tU = U.copy()
    acc = 0.0
    border_rows(mesh, U, tU, L, D, w, ws[23])  # once per step in correct_step
    for _ in range(reps):
        # as in the step corrector: borders ready, forward-difference df/dp
        acc += assemble(rhs, jac, has_jac, mesh, U, T, p, kpar, U, U, tU, p[kpar], 0.0, 0.0, 1.0, L, D, w, ws,
                        False, True, False)
        if mode == 1:
            acc += condense_interior(ws, m, n)
        elif mode == 4 or mode == 5:
            acc += condensed_solve(U, ws, m)
            for _ in range(10):
                acc += residual(rhs, mesh, U, T, p, kpar, U, U, tU, p[kpar], 0.0, 0.0, 1.0, L, D, w, ws)
                if mode == 5:
                    chord_solve(U, ws, m)
                    acc += ws[8][0, 0, 0]
        elif mode >= 2:
            acc += condensed_solve(U, ws, m)
            if mode == 3:
                acc += abs(multipliers_of(ws[10])[0])
    return acc


@njit(types.void(F64_2D, F64_3D, types.int64, types.int64, F64_2D, F64_2D, F64_2D), cache=True)
def branch_profiles(o_mesh, o_U, m, npts, lo, hi, times):
    """Per stored orbit: extrema of every component (:func:`profile_extrema`) and the
    normalized node times."""
    for i in range(npts):
        profile_extrema(o_mesh[i], o_U[i], m, lo[i], hi[i])
        times[i, :] = node_times(o_mesh[i], m)


@njit(
    types.int64(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_2D, types.float64, F64_1D, types.int64, F64_2D,
                F64_2D, F64_2D, types.float64, types.float64, types.float64, F64_2D, F64_2D, F64_1D,
                F64_3D, F64_3D, F64_2D, F64_2D, F64_3D, F64_2D, F64_2D),
    cache=True,
)
def system_entry(rhs, jac, has_jac, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, L, D, w,
                 E_out, bU_out, bg_out, br_out, sol_out, solg_out, Mon_out):
    """Python-callable (tests): assemble the collocation system at (U, T, p), copy the blocks
    (before elimination) to E_out, bU_out, bg_out, br_out, then solve it by condensation into
    sol_out, solg_out (both right-hand sides) and Mon_out. Returns the determinant sign."""
    m = L.shape[0]
    n = U.shape[1]
    N = mesh.shape[0] - 1
    ws = alloc_workspace(N, m, n)
    assemble(rhs, jac, has_jac, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, 1.0, L, D, w, ws)
    E_out[:, :, :] = ws[0]
    bU_out[:, :, :] = ws[1]
    bg_out[:, :] = ws[2]
    br_out[:, :] = ws[3]
    sgn = condensed_solve(U, ws, m)
    sol_out[:, :, :] = ws[8]
    solg_out[:, :] = ws[9]
    Mon_out[:, :] = ws[10]
    return sgn


@njit(
    types.float64(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_2D, types.float64, F64_1D, types.int64, F64_2D,
                  F64_2D, F64_2D, types.float64, types.float64, types.float64, F64_2D, F64_2D, F64_1D,
                  F64_2D, types.float64, F64_1D, F64_3D, F64_2D),
    cache=True,
)
def chord_entry(rhs, jac, has_jac, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, L, D, w,
                U2, T2, p2, sol_out, solg_out):
    """Python-callable (tests): factor the collocation Jacobian at (U, T, p), then one chord
    step at (U2, T2, p2): the residual there solved with the Jacobian of (U, T, p) by
    :func:`chord_solve`. The update goes to sol_out[0], solg_out[0]; sol_out[1], solg_out[1]
    get the tangent of the factorization. Returns the residual inf-norm at (U2, T2, p2)."""
    m = L.shape[0]
    n = U.shape[1]
    N = mesh.shape[0] - 1
    ws = alloc_workspace(N, m, n)
    assemble(rhs, jac, has_jac, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, 1.0, L, D, w, ws)
    condensed_solve(U, ws, m)
    res = residual(rhs, mesh, U2, T2, p2, kpar, Uprev, U0, tU0, p0, tp0, ds, 1.0, L, D, w, ws)
    chord_solve(U2, ws, m)
    sol_out[:, :, :] = ws[8]
    solg_out[:, :] = ws[9]
    return res


@njit(
    types.float64(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_2D, types.float64, F64_1D, types.int64, F64_2D,
                  F64_2D, F64_2D, types.float64, types.float64, types.float64, F64_2D, F64_2D, F64_1D,
                  F64_2D, F64_2D, types.float64, types.float64, F64_2D, types.float64, F64_1D, F64_3D, F64_2D),
    cache=True,
)
def reborder_entry(rhs, jac, has_jac, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, L, D, w,
                   Uprev2, tU02, p02, tp02, U2, T2, p2, sol_out, solg_out):
    """Python-callable (tests): factor the collocation Jacobian at (U, T, p) bordered with
    (Uprev, tU0, tp0), re-border it with (Uprev2, tU02, tp02) (:func:`reborder`), then one
    chord step at (U2, T2, p2) with the new borders (U0 = Uprev2, p0 = p02, same ds). The
    update goes to sol_out[0], solg_out[0], the tangent of the re-bordered factorization to
    sol_out[1], solg_out[1]. Returns the residual inf-norm at (U2, T2, p2)."""
    m = L.shape[0]
    n = U.shape[1]
    N = mesh.shape[0] - 1
    ws = alloc_workspace(N, m, n)
    assemble(rhs, jac, has_jac, mesh, U, T, p, kpar, Uprev, U0, tU0, p0, tp0, ds, 1.0, L, D, w, ws)
    condensed_solve(U, ws, m, False)
    border_rows(mesh, Uprev2, tU02, L, D, w, ws[23])
    reborder(U, ws, m, n, 1.0, tp02)
    res = residual(rhs, mesh, U2, T2, p2, kpar, Uprev2, Uprev2, tU02, p02, tp02, ds, 1.0, L, D, w, ws)
    chord_solve(U2, ws, m)
    _back_substitute(ws, m, n, 1)
    sol_out[:, :, :] = ws[8]
    solg_out[:, :] = ws[9]
    return res
