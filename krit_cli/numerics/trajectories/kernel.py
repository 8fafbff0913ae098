"""The driver kernel of a trajectory (scipy's ``ivp.py`` for krit): step control around
:mod:`.dopri5` / :mod:`.rodas4`, outputs at requested times, events (:mod:`.events`) and stops;
the single-trajectory and the parallel ensemble entry points."""

import numpy as np
from numba import njit, prange

from ..core.derivatives import fd_jacobian_forward
from .common import (
    DIVERGED,
    ENSEMBLE_SIG,
    ENTERED,
    EVENT,
    FO_ATOL,
    FO_BETA,
    FO_BOUND,
    FO_H0,
    FO_HMAX,
    FO_RTOL,
    IO_FIXED,
    IO_MAX_STEPS,
    IO_METHOD,
    IO_SEC_HITS,
    IO_STORE_STEPS,
    IO_USE_REGION,
    MAX_STEPS,
    METHOD_DOPRI5,
    NONFINITE,
    SINGLE_SIG,
    STEP_TOO_SMALL,
    ST_LEN,
    ST_NEV,
    ST_NEV_ALL,
    ST_NJAC,
    ST_NOUT,
    ST_NREJ,
    ST_NRHS,
    ST_NSTEPS,
    T_END,
    _EPS,
    _err_norm,
    _initial_step,
    dense_eval,
)
from .dopri5 import _dopri5_dense, _dopri5_step
from .events import _bad_state, _crossed, _locate_on_dense, _plane_value, _which_ellipsoid
from .rodas4 import _hermite_dense, _rodas4_step


# ---- the driver -------------------------------------------------------------------------
@njit(cache=True)
def solve_core(
    rhs,
    jac,
    has_jac,
    region,
    x0,
    p,
    t0,
    t1,
    iopt,
    fopt,
    t_eval,
    pl_normal,
    pl_point,
    pl_dir,
    pl_term,
    ell_c,
    ell_P,
    ell_lvl,
    sec_point,
    sec_normal,
    sec_radius,
    sec_dir,
    out_t,
    out_x,
    ev_t,
    ev_x,
    ev_id,
    x_end,
    stats,
):
    """Integrate x' = f(x, p) from t0 to t1; returns (status, attractor, t_end, out_t, out_x).

    Attractor indices: ellipsoid k -> k; secant disc j -> n_ell + j; region g -> n_ell + n_sec.
    ``out_t``/``out_x`` are returned because step storage (iopt[IO_STORE_STEPS]) may grow them.
    """
    n = x0.shape[0]
    method = iopt[IO_METHOD]
    max_steps = iopt[IO_MAX_STEPS]
    store_steps = iopt[IO_STORE_STEPS] != 0
    use_region = iopt[IO_USE_REGION] != 0
    hits_needed = max(1, iopt[IO_SEC_HITS])
    fixed = iopt[IO_FIXED] != 0
    rtol = fopt[FO_RTOL]
    atol = fopt[FO_ATOL]
    hmax = fopt[FO_HMAX]
    bound = fopt[FO_BOUND]
    beta = fopt[FO_BETA]
    n_ell = ell_c.shape[0]
    n_sec = sec_point.shape[0]
    n_pl = pl_normal.shape[0]
    n_eval = t_eval.shape[0]
    cap_ev = ev_t.shape[0]
    sgn = 1.0 if t1 >= t0 else -1.0
    need_dense = n_eval > 0 or n_pl > 0 or n_sec > 0 or use_region

    for k in range(stats.shape[0]):
        stats[k] = 0
    x = x0.copy()
    x1 = np.empty(n)
    y = np.empty(n)
    e = np.empty(n)
    d = np.empty(n)
    rc = np.zeros((5, n))
    f0 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    k5 = np.empty(n)
    k6 = np.empty(n)
    f1 = np.empty(n)  # k7 of DOPRI5 (FSAL), f(x1) for RODAS4
    U = np.empty((6, n))
    J = np.empty((n, n))
    Emat = np.empty((n, n))
    piv = np.zeros(n, dtype=np.int64)
    pl_count = np.zeros(n_pl, dtype=np.int64)
    pl_s0 = np.empty(n_pl)
    sec_s0 = np.empty(n_sec)
    sec_hits = np.zeros(n_sec, dtype=np.int64)
    # candidates of a step: (theta, kind, index); kind 0 plane, 1 secant disc, 2 region
    cand_th = np.empty(n_pl + n_sec + 1)
    cand_kind = np.empty(n_pl + n_sec + 1, dtype=np.int64)
    cand_idx = np.empty(n_pl + n_sec + 1, dtype=np.int64)

    n_rhs = 0
    n_steps = 0
    n_rej = 0
    n_jac = 0
    n_out = 0
    n_ev = 0
    n_ev_all = 0
    status = -1
    attractor = -1
    t = t0
    t_end = t0

    rhs(x, p, f0)
    n_rhs += 1
    # --- initial checks
    i_eval = 0
    while i_eval < n_eval and sgn * (t_eval[i_eval] - t0) <= 0.0:
        out_t[n_out] = t_eval[i_eval]
        out_x[n_out, :] = x
        n_out += 1
        i_eval += 1
    if store_steps:
        out_t[0] = t0
        out_x[0, :] = x
        n_out = 1
    g_old = 1.0
    if use_region:
        g_old = region(x, p)
    if _bad_state(x, bound):
        status = DIVERGED
    else:
        k = _which_ellipsoid(x, ell_c, ell_P, ell_lvl, d)
        if k >= 0:
            status = ENTERED
            attractor = k
        elif use_region and g_old < 0.0:
            status = ENTERED
            attractor = n_ell + n_sec
    for k in range(n_pl):
        pl_s0[k] = _plane_value(pl_normal[k], pl_point[k], x)
    for k in range(n_sec):
        sec_s0[k] = _plane_value(sec_normal[k], sec_point[k], x)

    order = 5.0 if method == METHOD_DOPRI5 else 4.0
    h_abs = fopt[FO_H0]
    if status < 0 and h_abs <= 0.0:
        h_abs = _initial_step(rhs, x, f0, p, t0, t1, order, rtol, atol, hmax, y, k2)
        n_rhs += 1
    h_abs = min(h_abs, hmax)
    log_err_old = np.log(1e-4)
    fac = 1.0
    err = 0.0
    last_rejected = False
    last_nonfinite = False
    jac_fresh = False
    n_attempts = 0

    while status < 0:
        if sgn * (t - t1) >= 0.0:
            status = T_END
            break
        if n_attempts >= max_steps:
            status = MAX_STEPS
            break
        if h_abs < 10.0 * _EPS * max(1.0, abs(t)):
            status = NONFINITE if last_nonfinite else STEP_TOO_SMALL
            break
        last_step = False
        if h_abs >= abs(t1 - t) * (1.0 - 4.0 * _EPS) or (fixed and h_abs >= abs(t1 - t) * (1.0 - 1e-8)):
            h_abs = abs(t1 - t)
            last_step = True
        h = sgn * h_abs
        n_attempts += 1

        # ---- attempt a step
        if method == METHOD_DOPRI5:
            _dopri5_step(rhs, x, p, h, f0, k2, k3, k4, k5, k6, f1, y, x1, e)
            n_rhs += 6
            err = _err_norm(e, x, x1, rtol, atol)
        else:
            if not jac_fresh:
                if has_jac:
                    jac(x, p, J)
                else:
                    fd_jacobian_forward(rhs, x, p, f0, J, y, e)
                    n_rhs += n
                n_jac += 1
                jac_fresh = True
            ok = _rodas4_step(rhs, x, f0, p, h, J, Emat, piv, U, y, e, x1)
            if ok:
                n_rhs += 5
                err = _err_norm(U[5], x, x1, rtol, atol)
            else:
                err = np.inf
        if fixed and np.isfinite(err):
            err = 0.0

        if not np.isfinite(err):
            n_rej += 1
            last_rejected = True
            last_nonfinite = True
            h_abs *= 0.25
            continue
        last_nonfinite = False
        expo = 1.0 / order - 0.75 * beta
        if err > 1.0:
            n_rej += 1
            fac = max(0.2, 0.9 * err ** (-expo))
            h_abs *= fac
            last_rejected = True
            continue

        # ---- accepted
        n_steps += 1
        if fixed:
            fac = 1.0
        else:
            errc = max(err, 1e-10)
            # PI control with Lund stabilisation (HNW I, sec. II.4; as in DOPRI5): 0.9 err^-expo err_old^beta
            fac = 0.9 * np.exp(beta * log_err_old - expo * np.log(errc))
            fac = min(10.0, max(0.2, fac))
            if last_rejected:
                fac = min(fac, 1.0)
        log_err_old = np.log(max(err, 1e-4))
        last_rejected = False
        t_new = t1 if last_step else (t0 + sgn * n_steps * h_abs if fixed else t + h)
        if method == METHOD_DOPRI5:
            if need_dense:
                _dopri5_dense(x, x1, f0, k3, k4, k5, k6, f1, h, rc)
        else:
            rhs(x1, p, f1)
            n_rhs += 1
            jac_fresh = False
            if need_dense:
                _hermite_dense(x, x1, f0, f1, h, rc)

        if _bad_state(x1, bound):
            status = DIVERGED
            t = t_new
            for i in range(n):
                x[i] = x1[i]
            break

        # ---- events inside the step
        tol_theta = 1e-13 * max(1.0, abs(t_new)) / h_abs
        n_cand = 0
        for k in range(n_pl):
            s1 = _plane_value(pl_normal[k], pl_point[k], x1)
            if _crossed(pl_s0[k], s1, pl_dir[k]):
                th = _locate_on_dense(rc, pl_s0[k], s1, tol_theta, y, True, pl_normal[k], pl_point[k], region, p)
                cand_th[n_cand] = th
                cand_kind[n_cand] = 0
                cand_idx[n_cand] = k
                n_cand += 1
            pl_s0[k] = s1
        for k in range(n_sec):
            s1 = _plane_value(sec_normal[k], sec_point[k], x1)
            if _crossed(sec_s0[k], s1, sec_dir[k]):
                th = _locate_on_dense(rc, sec_s0[k], s1, tol_theta, y, True, sec_normal[k], sec_point[k], region, p)
                cand_th[n_cand] = th
                cand_kind[n_cand] = 1
                cand_idx[n_cand] = k
                n_cand += 1
            sec_s0[k] = s1
        if use_region:
            g1 = region(x1, p)
            if g_old >= 0.0 and g1 < 0.0:
                th = _locate_on_dense(rc, g_old, g1, tol_theta, y, False, y, y, region, p)  # no plane: y, y unused
                cand_th[n_cand] = th
                cand_kind[n_cand] = 2
                cand_idx[n_cand] = 0
                n_cand += 1
            g_old = g1
        # process candidates in time order (insertion sort of a handful)
        for a_ in range(1, n_cand):
            j = a_
            while j > 0 and cand_th[j - 1] > cand_th[j]:
                tmp = cand_th[j]
                cand_th[j] = cand_th[j - 1]
                cand_th[j - 1] = tmp
                ti = cand_kind[j]
                cand_kind[j] = cand_kind[j - 1]
                cand_kind[j - 1] = ti
                ti = cand_idx[j]
                cand_idx[j] = cand_idx[j - 1]
                cand_idx[j - 1] = ti
                j -= 1
        stop_theta = 2.0
        stop_status = -1
        stop_attr = -1
        for c in range(n_cand):
            th = cand_th[c]
            kind = cand_kind[c]
            k = cand_idx[c]
            dense_eval(rc, th, y)
            if kind == 0:
                n_ev_all += 1
                if n_ev < cap_ev:
                    ev_t[n_ev] = t + th * h
                    ev_x[n_ev, :] = y
                    ev_id[n_ev] = k
                    n_ev += 1
                pl_count[k] += 1
                if pl_term[k] > 0 and pl_count[k] >= pl_term[k]:
                    stop_theta = th
                    stop_status = EVENT
                    stop_attr = -1
                    break
            elif kind == 1:
                dist2 = 0.0
                for i in range(n):
                    dist2 += (y[i] - sec_point[k, i]) ** 2
                if dist2 < sec_radius[k] * sec_radius[k]:
                    sec_hits[k] += 1
                    if sec_hits[k] >= hits_needed:
                        stop_theta = th
                        stop_status = ENTERED
                        stop_attr = n_ell + k
                        break
                else:
                    sec_hits[k] = 0
            else:
                stop_theta = th
                stop_status = ENTERED
                stop_attr = n_ell + n_sec
                break
        if stop_status < 0 and n_ell > 0:
            k = _which_ellipsoid(x1, ell_c, ell_P, ell_lvl, d)
            if k >= 0:
                stop_theta = 1.0
                stop_status = ENTERED
                stop_attr = k

        # ---- outputs at requested times up to the stop
        t_stop = t_new if stop_theta >= 1.0 else t + stop_theta * h
        while i_eval < n_eval and sgn * (t_eval[i_eval] - t_stop) <= 0.0:
            te = t_eval[i_eval]
            out_t[n_out] = te
            if te == t_new:
                out_x[n_out, :] = x1
            else:
                dense_eval(rc, (te - t) / h, out_x[n_out])
            n_out += 1
            i_eval += 1

        if stop_status >= 0:
            status = stop_status
            attractor = stop_attr
            if stop_theta >= 1.0:
                for i in range(n):
                    x[i] = x1[i]
                t = t_new
            else:
                dense_eval(rc, stop_theta, x)
                t = t_stop
        else:
            t = t_new
            for i in range(n):
                x[i] = x1[i]
                f0[i] = f1[i]
        if store_steps:
            if n_out >= out_t.shape[0]:
                cap = 2 * out_t.shape[0] + 16
                new_t = np.empty(cap)
                new_x = np.empty((cap, n))
                new_t[:n_out] = out_t[:n_out]
                new_x[:n_out, :] = out_x[:n_out, :]
                out_t = new_t
                out_x = new_x
            out_t[n_out] = t
            out_x[n_out, :] = x
            n_out += 1
        if not fixed:
            h_abs = min(h_abs * fac, hmax)

    t_end = t
    for i in range(n):
        x_end[i] = x[i]
    stats[ST_NRHS] = n_rhs
    stats[ST_NSTEPS] = n_steps
    stats[ST_NREJ] = n_rej
    stats[ST_NJAC] = n_jac
    stats[ST_NOUT] = n_out
    stats[ST_NEV] = n_ev
    stats[ST_NEV_ALL] = n_ev_all
    return status, attractor, t_end, out_t, out_x


@njit(SINGLE_SIG, cache=True)
def solve_single_entry(
    rhs, jac, has_jac, region, x0, p, t0, t1, iopt, fopt, t_eval,
    pl_normal, pl_point, pl_dir, pl_term, ell_c, ell_P, ell_lvl,
    sec_point, sec_normal, sec_radius, sec_dir,
    out_t, out_x, ev_t, ev_x, ev_id, x_end, stats,
):  # fmt: skip
    """Python-callable :func:`solve_core` for one trajectory."""
    return solve_core(
        rhs, jac, has_jac, region, x0, p, t0, t1, iopt, fopt, t_eval,
        pl_normal, pl_point, pl_dir, pl_term, ell_c, ell_P, ell_lvl,
        sec_point, sec_normal, sec_radius, sec_dir,
        out_t, out_x, ev_t, ev_x, ev_id, x_end, stats,
    )  # fmt: skip


@njit(ENSEMBLE_SIG, parallel=True, cache=True)
def solve_ensemble_entry(
    rhs, jac, has_jac, region, X0, p, t0, t1, iopt, fopt,
    pl_normal, pl_point, pl_dir, pl_term, ell_c, ell_P, ell_lvl,
    sec_point, sec_normal, sec_radius, sec_dir,
    X_end, t_end, status, attractor, stats,
):  # fmt: skip
    """Many trajectories in parallel (prange); each one is exactly a :func:`solve_core` run."""
    N = X0.shape[0]
    n = X0.shape[1]
    for m in prange(N):
        t_eval = np.empty(0)
        out_t = np.empty(0)
        out_x = np.empty((0, n))
        ev_t = np.empty(0)
        ev_x = np.empty((0, n))
        ev_id = np.empty(0, dtype=np.int64)
        x0 = X0[m].copy()
        xe = np.empty(n)
        st = np.empty(ST_LEN, dtype=np.int64)
        s, a, te, _, _ = solve_core(
            rhs, jac, has_jac, region, x0, p, t0, t1, iopt, fopt, t_eval,
            pl_normal, pl_point, pl_dir, pl_term, ell_c, ell_P, ell_lvl,
            sec_point, sec_normal, sec_radius, sec_dir,
            out_t, out_x, ev_t, ev_x, ev_id, xe, st,
        )  # fmt: skip
        status[m] = s
        attractor[m] = a
        t_end[m] = te
        for i in range(n):
            X_end[m, i] = xe[i]
        for k in range(ST_LEN):
            stats[m, k] = st[k]
