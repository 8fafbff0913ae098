"""Compiled switched integration: the restart loop of a gain schedule inside numba.

:func:`scheduled_core` calls the integrator's driver
(:func:`krit_cli.numerics.trajectories.kernel.solve_core`) once per segment with the parameter
vector of the current mode (gain value + the packed leaving/entering region read by the
region event, :mod:`.regions`); a segment ends at the located region event (a switch: the next
segment starts from the located state with the other vector), at the inside law's ellipsoid
(converged), at t1 or at an integrator stop. No Python round trip per switch, and in an
ensemble every run has its own end time.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange, types

from ..core.signatures import F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE
from ..trajectories import common as _k
from ..trajectories import kernel as _tk

CHATTERING = 100
F64_3D = types.float64[:, :, ::1]


@njit(cache=True)
def scheduled_core(rhs, jac, has_jac, region, x0, p_in, p_out, mode0, t0, t1, iopt, fopt, t_eval,
                   ell_c, ell_P, ell_lvl, max_switches, slide_dwell,
                   out_t, out_x, out_mode, sw_t, sw_x, sw_to, x_end, stats, res):
    """Switched run from (t0, x0) in mode ``mode0`` (1 inside, 0 outside) to t1.

    Writes samples at ``t_eval`` into out_t/out_x/out_mode, the first len(sw_t) switches into
    sw_t/sw_x/sw_to, the end state into x_end, counters (summed over segments, layout of the
    integrator's stats; ST_NOUT the samples written) into stats, res[0] = t_end, res[1] = sliding
    time. Returns (status, switches, final mode)."""
    n = x0.shape[0]
    pl_n = np.zeros((0, n))
    pl_p = np.zeros((0, n))
    pl_d = np.zeros(0, dtype=np.int64)
    pl_t = np.zeros(0, dtype=np.int64)
    sec_p = np.zeros((0, n))
    sec_n = np.zeros((0, n))
    sec_r = np.zeros(0)
    sec_d = np.zeros(0, dtype=np.int64)
    e_c = np.zeros((0, n))
    e_P = np.zeros((0, n, n))
    e_l = np.zeros(0)
    ev_t = np.zeros(0)
    ev_x = np.zeros((0, n))
    ev_id = np.zeros(0, dtype=np.int64)
    st = np.zeros(stats.shape[0], dtype=np.int64)
    for k in range(stats.shape[0]):
        stats[k] = 0
    xe = np.empty(n)
    x = x0.copy()
    t = t0
    mode = mode0
    n_out = 0
    n_sw = 0
    last = t0
    sliding = 0.0
    status = -1
    while True:
        inside = mode == 1
        p = p_in if inside else p_out
        n_ell = ell_c.shape[0] if inside else 0
        stops = _tk.Stops(pl_n, pl_p, pl_d, pl_t, ell_c if inside else e_c, ell_P if inside else e_P,
                         ell_lvl if inside else e_l, sec_p, sec_n, sec_r, sec_d)
        s, a, t_stop, _, _ = _tk.solve_core(
            rhs, jac, has_jac, region, _tk.TrajStart(x, p, t, t1, t_eval[n_out:]), _tk.TrajOptions(iopt, fopt), stops,
            _tk.TrajOut(out_t[n_out:], out_x[n_out:], ev_t, ev_x, ev_id, xe, st),
        )
        m = st[_k.ST_NOUT]
        for q in range(n_out, n_out + m):
            out_mode[q] = mode
        n_out += m
        stats[_k.ST_NRHS] += st[_k.ST_NRHS]
        stats[_k.ST_NSTEPS] += st[_k.ST_NSTEPS]
        stats[_k.ST_NREJ] += st[_k.ST_NREJ]
        stats[_k.ST_NJAC] += st[_k.ST_NJAC]
        for i in range(n):
            x[i] = xe[i]
        t = t_stop
        if not (s == _k.ENTERED and a == n_ell):
            status = s
            break
        dwell = t - last
        if n_sw > 0 and dwell < slide_dwell:
            sliding += dwell
        last = t
        mode = 1 - mode
        if n_sw < sw_t.shape[0]:
            sw_t[n_sw] = t
            sw_to[n_sw] = mode
            for i in range(n):
                sw_x[n_sw, i] = x[i]
        n_sw += 1
        if n_sw >= max_switches:
            status = CHATTERING
            break
        if t >= t1:
            status = _k.T_END
            break
    for i in range(n):
        x_end[i] = x[i]
    stats[_k.ST_NOUT] = n_out
    res[0] = t
    res[1] = sliding
    return status, n_sw, mode


SINGLE_SIG = types.Tuple((types.int64, types.int64, types.int64))(
    RHS_TYPE, JAC_TYPE, types.boolean, _k.REGION_TYPE, F64_1D, F64_1D, F64_1D, types.int64, types.float64,
    types.float64, I64_1D, F64_1D, F64_1D, F64_2D, F64_3D, F64_1D, types.int64, types.float64,
    F64_1D, F64_2D, I64_1D, F64_1D, F64_2D, I64_1D, F64_1D, I64_1D, F64_1D,
)


@njit(SINGLE_SIG, cache=True)
def scheduled_single_entry(rhs, jac, has_jac, region, x0, p_in, p_out, mode0, t0, t1, iopt, fopt, t_eval,
                           ell_c, ell_P, ell_lvl, max_switches, slide_dwell,
                           out_t, out_x, out_mode, sw_t, sw_x, sw_to, x_end, stats, res):
    """Python-callable :func:`scheduled_core`."""
    return scheduled_core(rhs, jac, has_jac, region, x0, p_in, p_out, mode0, t0, t1, iopt, fopt, t_eval,
                          ell_c, ell_P, ell_lvl, max_switches, slide_dwell,
                          out_t, out_x, out_mode, sw_t, sw_x, sw_to, x_end, stats, res)


ENSEMBLE_SIG = types.void(
    RHS_TYPE, JAC_TYPE, types.boolean, _k.REGION_TYPE, F64_2D, F64_1D, F64_1D, I64_1D, types.float64,
    I64_1D, F64_1D, F64_2D, F64_3D, F64_1D, types.int64, types.float64,
    F64_2D, F64_1D, I64_1D, I64_1D, F64_1D, I64_1D, types.int64[:, ::1],
)


@njit(ENSEMBLE_SIG, parallel=True, cache=True)
def scheduled_ensemble_entry(rhs, jac, has_jac, region, X0, p_in, p_out, mode0, t1, iopt, fopt,
                             ell_c, ell_P, ell_lvl, max_switches, slide_dwell,
                             X_end, t_end, status, n_switches, sliding, final_mode, stats):
    """Every row of X0 from t = 0 to t1 by :func:`scheduled_core` (prange; no samples kept)."""
    N = X0.shape[0]
    n = X0.shape[1]
    for r in prange(N):
        te = np.zeros(0)
        ot = np.zeros(0)
        ox = np.zeros((0, n))
        om = np.zeros(0, dtype=np.int64)
        swt = np.zeros(0)
        swx = np.zeros((0, n))
        swto = np.zeros(0, dtype=np.int64)
        xe = np.empty(n)
        st = np.zeros(stats.shape[1], dtype=np.int64)
        res = np.zeros(2)
        s, k, md = scheduled_core(rhs, jac, has_jac, region, X0[r].copy(), p_in, p_out, mode0[r], 0.0, t1, iopt,
                                  fopt, te, ell_c, ell_P, ell_lvl, max_switches, slide_dwell,
                                  ot, ox, om, swt, swx, swto, xe, st, res)
        status[r] = s
        n_switches[r] = k
        final_mode[r] = md
        t_end[r] = res[0]
        sliding[r] = res[1]
        for i in range(n):
            X_end[r, i] = xe[i]
        for q in range(stats.shape[1]):
            stats[r, q] = st[q]
