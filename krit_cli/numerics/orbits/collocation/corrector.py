"""The Newton corrector of a continuation step: full Newton with the tangent as a second right-hand side,
and chord (modified) Newton that replays a stored factorization (Deuflhard, *Newton Methods for Nonlinear
Problems*, 2004, sec. 2.1.4), with the cost model that chooses between them."""

import math
import numpy as np
from numba import njit

from .assemble import _l2dot, assemble, border_rows, residual
from .common import CHORD_FINISH
from .condense import _back_substitute, _replay, condensed_solve, reborder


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


@njit(cache=True, inline="always")
def _factor(rhs, jac, has_jac, tab, mesh, ws, U, Tp, p, kpar, anc, pw, reuse_f, borders_ready, central_dp):
    """One Newton linearisation: assemble the collocation system at (U, T = Tp[0], p) (arguments of
    :func:`assemble`) and factor it by condensation (:func:`condensed_solve`, no back-substitution).
    Returns (residual inf-norm, determinant sign; 0 when the residual is not finite or the matrix
    is singular)."""
    res = assemble(rhs, jac, has_jac, mesh, U, Tp[0], p, kpar, anc.U0, anc.U0, anc.tU0, anc.p0, anc.tp0, anc.ds, pw,
                   tab.L, tab.D, tab.w, ws, reuse_f, borders_ready, central_dp)
    if not np.isfinite(res):
        return res, 0
    sgn = condensed_solve(U, ws, tab.L.shape[0], False)
    ws.cnt[0] += 1
    return res, sgn


@njit(cache=True)
def correct(rhs, jac, has_jac, tab, mesh, ws, U, Tp, p, kpar, anc, nk, tU_new, tTp_new):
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
    sol, solg, cnt = ws.sol, ws.solg, ws.cnt
    L, D, w = tab.L, tab.D, tab.w
    m = L.shape[0]
    Uprev = U0 = anc.U0
    tU0, p0, tp0, ds = anc.tU0, anc.p0, anc.tp0, anc.ds
    tol, maxit, chord, pw = nk.tol, nk.maxit, nk.chord, nk.pw
    Nm1 = U.shape[0]
    n = U.shape[1]
    last_du = np.inf
    umax = _max_abs(U, Tp[0], p[kpar])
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
            res, sgn = _factor(rhs, jac, has_jac, tab, mesh, ws, U, Tp, p, kpar, anc, pw, False, False, True)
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
def _max_abs(U, T, pk):
    """max(|U|, |T|, |p_k|), the scale of the step's tolerances."""
    umax = 0.0
    for r in range(U.shape[0]):
        for a in range(U.shape[1]):
            umax = max(umax, abs(U[r, a]))
    return max(umax, abs(T), abs(pk))


@njit(cache=True)
def _refactor_cheaper(theta, est, d_fact, tgt, fact_cost):
    """Whether refactoring at this iterate is predicted cheaper than more chord iterations.

    Chord contraction is ~ K |u_fact - u*|, so a Jacobian at this iterate (error ~ est) contracts
    by theta est / d_fact, and its Newton update leaves an error ~ that contraction times est;
    iterations to reach ``tgt``: log(tgt / est) / log(theta) (Deuflhard 2004, sec. 2.1.4).
    """
    k_chord = math.log(tgt / est) / math.log(theta) if theta > 0.0 else 0.0
    th_new = theta * est / d_fact
    e_new = th_new * est
    k_new = 0.0
    if e_new > tgt and th_new > 0.0:
        k_new = math.log(tgt / e_new) / math.log(th_new)
    return fact_cost + k_new < k_chord


@njit(cache=True)
def correct_step(rhs, jac, has_jac, tab, mesh, ws, U, Tp, p, kpar, anc, nk, lagged, tU_new, tTp_new):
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
    sol, solg, cnt = ws.sol, ws.solg, ws.cnt
    L, D, w = tab.L, tab.D, tab.w
    m = L.shape[0]
    Uprev = U0 = anc.U0
    tU0, p0, tp0, ds = anc.tU0, anc.p0, anc.tp0, anc.ds
    tol, maxit, chord, pw = nk.tol, nk.maxit, nk.chord, nk.pw
    target, fact_cost = nk.target, nk.fact_cost
    bUo = ws.bUo
    Nm1 = U.shape[0]
    n = U.shape[1]
    umax = _max_abs(U, Tp[0], p[kpar])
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
                    res, sgn = _factor(rhs, jac, has_jac, tab, mesh, ws, U, Tp, p, kpar, anc, pw, have_f, True, False)
                    if sgn == 0:
                        return -1, 0, -1
                _back_substitute(ws, m, n, 1)  # tangent of the factorization that gave the update
                if not _unit_tangent(mesh, sol, solg, L, w, m, pw, tU_new, tTp_new):
                    return -1, 0, -1
                keq = _newton_equivalent(it, du0, du1, small, maxit) if chord > 0.0 else it
                return it, sgn, keq
        if it > 0 and not last_newton and (est <= target * (1.0 + umax) or tiny_res):
            need = True  # chord iterations converged: a Newton update finishes
        if need:
            res, sgn = _factor(rhs, jac, has_jac, tab, mesh, ws, U, Tp, p, kpar, anc, pw, have_f, True, False)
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
            if _refactor_cheaper(theta, est, d_fact, target * (1.0 + umax), fact_cost):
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
