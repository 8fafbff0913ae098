"""The continuation loop of periodic orbits (predictor, corrector, step control, Floquet multipliers,
LPC/PD/NS/BPC test functions and their location by secant iteration, mesh adaptation, stop rules)."""

import math
import numpy as np
from numba import njit, types

from ...core.signatures import C128_2D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE
from ..floquet import multipliers_of, ns_test, pd_test, trivial_index
from .assemble import _l2dot, alloc_workspace
from .common import (
    F64_3D,
    I_HOMKIND,
    I_NADAPT,
    I_NCHORD,
    I_NEWTON_START,
    I_NFACT,
    I_NFAIL,
    I_NJUMP,
    I_NPTS,
    I_NSP,
    I_NUNLAB,
    I_STATUS,
    SP_BPC,
    SP_LPC,
    SP_NS,
    SP_PD,
    ST_HOMOCLINIC,
    ST_MAX_POINTS,
    ST_RANGE,
    ST_SHRANK,
    ST_START_FAILED,
    ST_STEP_TOO_SMALL,
    S_ADAPT,
    S_AMP_MIN,
    S_CHORD,
    S_CHORD_TARGET,
    S_DET_BPC,
    S_DET_LPC,
    S_DET_NS,
    S_DET_PD,
    S_DS,
    S_DS_MAX,
    S_DS_MIN,
    S_FACT_COST,
    S_JUMP,
    S_FAST_IT,
    S_FLQ_TOL,
    S_GROWTH,
    S_HOM_WIN,
    S_LAG,
    S_LOC_MAXIT,
    S_LOC_TOL,
    S_MAXIT,
    S_MAXP,
    S_PMAX,
    S_PMIN,
    S_PWEIGHT,
    S_QUAD,
    S_RETRY,
    S_TMAX,
    S_TOL,
)
from .corrector import correct, correct_step
from .mesh import _remesh, adapted_mesh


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


@njit(cache=True)
def _is_jump(mesh, U, Ua, dp, Ud, L, w, m, pw, limit):
    """True when the corrected orbit is farther than ``limit`` from the previous one.

    The corrected orbit lies on the hyperplane <u - u_a, t_a> = ds, at distance
    ds (1 + O(kappa ds)^2) from u_a on a smooth family (kappa its curvature in the arclength
    norm ||u||^2 = int_0^1 |U(t)|^2 dt + pw p^2): much farther means that the corrector
    converged onto another part of the family. ``Ud`` is workspace of U's shape.
    """
    for r in range(U.shape[0]):
        for a in range(U.shape[1]):
            Ud[r, a] = U[r, a] - Ua[r, a]
    return math.sqrt(_l2dot(mesh, Ud, Ud, L, w, m) + pw * dp * dp) > limit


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
    jump_ratio = sett[S_JUMP]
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
    Ud = np.empty_like(U)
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
            if have_fact and jump_ratio > 0.0 and _is_jump(mesh, U, Ua, p[kpar] - pa[kpar], Ud, L, w, m, pw,
                                                           jump_ratio * ds):
                info[I_NJUMP] += 1
                iters = -1
                have_fact = False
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
