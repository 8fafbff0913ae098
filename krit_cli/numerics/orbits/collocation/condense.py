"""The linear solve of the collocation Jacobian: condensation of parameters (Gaussian elimination of
the interior node blocks of every interval), the stable pairwise sweep of the reduced almost-block-diagonal
system (AUTO's REDUCE), the final dense (2n + 2) system and the back-substitution; the monodromy matrix
M = -P_N^{-1} P_0 from the rows the sweep leaves (Fairgrieve & Jepson, SIAM J. Numer. Anal. 28, 1991)."""

import numpy as np
from numba import njit

from .common import NRHS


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
