"""numba kernels of the recovery descent: one equilibrium point with everything eq. (5.3)
needs (Goman & Khramtsovsky 1998, section 5).

At an equilibrium F(x, delta) = 0 with F_x nonsingular the implicit function x(delta) has
dx/d(delta) = -F_x^{-1} F_delta, and the reduced gradient of W(x(delta), delta) is

    g = dW/d(delta) = W_delta + W_x dx/d(delta) = W_delta - W_x F_x^{-1} F_delta,

so eq. (5.3), d(delta) = k [W_x F_x^{-1} F_delta - W_delta] = -k g, is steepest descent of W
on the manifold. F_x is the model's analytic Jacobian or central differences; F_delta, W_x and
W_delta are central differences with the steps of :mod:`krit_cli.numerics.core.derivatives`
(truncation + rounding about 1e-10 relative for smooth functions).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

from ..core.derivatives import FD_STEP, jacobian, param_derivative
from ..core.newton import newton_core
from ..core.linalg import eigvals_real, lu_factor, lu_logdet, lu_solve
from ..core.stability import default_stability_tol, stability_class
from ..core.signatures import C128_1D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE


@njit(cache=True)
def _w(wfun, x, p, buf):
    wfun(x, p, buf)
    return buf[0]


@njit(cache=True)
def objective_gradients(wfun, x, p, idx, wx, wd):
    """W(x, p), W_x into ``wx`` and W_delta (the parameters ``idx``) into ``wd`` (central differences)."""
    buf = np.empty(1)
    w0 = _w(wfun, x, p, buf)
    xs = x.copy()
    for i in range(x.shape[0]):
        h = FD_STEP * max(1.0, abs(x[i]))
        xs[i] = x[i] + h
        wp = _w(wfun, xs, p, buf)
        xs[i] = x[i] - h
        wm = _w(wfun, xs, p, buf)
        xs[i] = x[i]
        wx[i] = (wp - wm) / (2.0 * h)
    ps = p.copy()
    for j in range(idx.shape[0]):
        k = idx[j]
        h = FD_STEP * max(1.0, abs(p[k]))
        ps[k] = p[k] + h
        wp = _w(wfun, x, ps, buf)
        ps[k] = p[k] - h
        wm = _w(wfun, x, ps, buf)
        ps[k] = p[k]
        wd[j] = (wp - wm) / (2.0 * h)
    return w0


@njit(cache=True)
def point_core(rhs, jac, has_jac, wfun, x, p, idx, J, Xd, g, ev):
    """Everything eq. (5.3) needs at the equilibrium (x, p).

    Writes J = F_x, Xd = dx/d(delta) = -F_x^{-1} F_delta (n x m), g = reduced gradient (m),
    ev = eigenvalues of F_x. Returns (ok, W, sign det F_x, log|det F_x|); ok is False when
    F_x is singular or a derivative is not finite.
    """
    n = x.shape[0]
    m = idx.shape[0]
    jacobian(rhs, jac, has_jac, x, p, J)
    col = np.empty(n)
    for j in range(m):
        param_derivative(rhs, x, p, idx[j], col)
        for i in range(n):
            Xd[i, j] = -col[i]
    wx = np.empty(n)
    wd = np.empty(m)
    w = objective_gradients(wfun, x, p, idx, wx, wd)
    eigvals_real(J, ev)
    LU = J.copy()
    piv = np.empty(n, dtype=np.int64)
    parity = lu_factor(LU, piv)
    sign, logdet = lu_logdet(LU, parity)
    if parity == 0:
        return False, w, 0.0, -np.inf
    for j in range(m):
        for i in range(n):
            col[i] = Xd[i, j]
        lu_solve(LU, piv, col)
        for i in range(n):
            Xd[i, j] = col[i]
    ok = np.isfinite(w)
    for j in range(m):
        s = wd[j]
        for i in range(n):
            s += wx[i] * Xd[i, j]
        g[j] = s
        ok = ok and np.isfinite(s)
    return ok, w, sign, logdet


@njit(
    types.Tuple((types.boolean, types.float64, types.float64, types.float64))(
        RHS_TYPE, JAC_TYPE, types.boolean, RHS_TYPE, F64_1D, F64_1D, I64_1D, F64_2D, F64_2D, F64_1D, C128_1D
    ),
    cache=True,
)
def point_entry(rhs, jac, has_jac, wfun, x, p, idx, J, Xd, g, ev):
    """Python-callable :func:`point_core` (explicit signature, cached)."""
    return point_core(rhs, jac, has_jac, wfun, x, p, idx, J, Xd, g, ev)


@njit(types.float64(RHS_TYPE, F64_1D, F64_1D), cache=True)
def objective_entry(wfun, x, p):
    """W(x, p) (Python-callable)."""
    buf = np.empty(1)
    wfun(x, p, buf)
    return buf[0]


# ---- the descent loop (eq. 5.3 steps until something needs Python: an end, a fold, a jump) ----
# return codes of descent_core
RUN_END = 0  # an end condition holds at the current point (which: ``end`` output)
RUN_BUDGET = 1  # n_max steps accepted in this call
RUN_FOLD = 2  # trial rejected for a lost equilibrium (Newton, det sign, new real unstable eigenvalue)
RUN_OSC = 3  # trial rejected for oscillatory growth above the allowed rate at a small step
RUN_STALLED = 4
# end codes
END_LEVEL, END_ROTATION, END_BOUND, END_MINIMUM = 1, 2, 3, 4
# rejection reasons
REJ_NEWTON, REJ_DET, REJ_APERIODIC, REJ_OSC, REJ_ARMIJO = 1, 2, 3, 4, 5
# fset: 0 k, 1 grow, 2 shrink, 3 newton_tol, 4 gradient level (gradient_tol W_0), 5 w_level,
#       6 rotation_rate (< 0: off), 7 oscillatory_growth, 8 oscillatory_jump_step, 9 min_step
# iset: 0 n_max, 1 max_corrector, 2 max_rejections, 3 stop_at_bound, 4..6 indices of p, q, r (-1: off)


@njit(cache=True)
def _classify(ev):
    """(stability code, number of real unstable eigenvalues, largest growth rate of a complex pair)."""
    tol = default_stability_tol(ev)
    code = stability_class(ev, tol)
    n_real = 0
    growth = -np.inf
    for i in range(ev.shape[0]):
        if abs(ev[i].imag) <= tol:
            if ev[i].real > tol:
                n_real += 1
        elif ev[i].real > growth:
            growth = ev[i].real
    return code, n_real, growth


@njit(cache=True)
def _direction(p, idx, g, rates, lower, upper, k, d, gp):
    """Projected, capped step of eq. (5.3) into d (gp: projected gradient); returns its size in rate units."""
    m = idx.shape[0]
    size = 0.0
    for j in range(m):
        u = p[idx[j]]
        gj = g[j]
        if (u <= lower[j] and gj > 0.0) or (u >= upper[j] and gj < 0.0):
            gj = 0.0
        gp[j] = gj
        d[j] = -k * rates[j] * rates[j] * gj
        size = max(size, abs(d[j]) / rates[j])
    scale = 1.0 / size if size > 1.0 else 1.0
    size = 0.0
    for j in range(m):
        u = p[idx[j]]
        dj = min(max(u + d[j] * scale, lower[j]), upper[j]) - u
        d[j] = dj
        size = max(size, abs(dj) / rates[j])
    return size


@njit(cache=True)
def _end_code(x, p, idx, W, gp, rates, lower, upper, fset, iset):
    if W <= fset[5]:
        return END_LEVEL
    if fset[6] >= 0.0 and iset[4] >= 0:
        s = x[iset[4]] ** 2 + x[iset[5]] ** 2 + x[iset[6]] ** 2
        if np.sqrt(s) <= fset[6]:
            return END_ROTATION
    if iset[3] != 0:
        for j in range(idx.shape[0]):
            u = p[idx[j]]
            if u <= lower[j] or u >= upper[j]:
                return END_BOUND
    gmax = 0.0
    for j in range(idx.shape[0]):
        gmax = max(gmax, abs(rates[j] * gp[j]))
    if gmax <= fset[4]:
        return END_MINIMUM
    return 0


@njit(cache=True)
def descent_core(rhs, jac, has_jac, wfun, x, p, idx, rates, lower, upper, fset, iset,
                 out_x, out_u, out_w, out_g, out_ev, out_res, info, d_out):
    """Descent steps of eq. (5.3) from the equilibrium (x, p) (updated in place to the last accepted point).

    Accepted points go to out_x (N, n), out_u (N, m), out_w (N,), out_g (N, m), out_ev (N, n), out_res (N,).
    Returns (code, accepted, k); ``info`` = (end or rejection reason, consecutive rejections, trial size,
    growth of the rejected trial); ``d_out`` = the last trial step.
    """
    n = x.shape[0]
    m = idx.shape[0]
    J = np.empty((n, n))
    Xd = np.empty((n, m))
    g = np.empty(m)
    ev = np.empty(n, dtype=np.complex128)
    Jn = np.empty((n, n))
    Xdn = np.empty((n, m))
    gn = np.empty(m)
    evn = np.empty(n, dtype=np.complex128)
    d = np.empty(m)
    gp = np.empty(m)
    ok, W, sgn, _ = point_core(rhs, jac, has_jac, wfun, x, p, idx, J, Xd, g, ev)
    code, n_real, growth = _classify(ev)
    k = fset[0]
    n_acc = 0
    rejected = 0
    xt = np.empty(n)
    pt = p.copy()
    while True:
        _direction(p, idx, g, rates, lower, upper, 1.0, d, gp)
        end = _end_code(x, p, idx, W, gp, rates, lower, upper, fset, iset)
        if end != 0:
            info[0] = end
            return RUN_END, n_acc, k
        if n_acc >= iset[0]:
            return RUN_BUDGET, n_acc, k
        size = _direction(p, idx, g, rates, lower, upper, k, d, gp)
        for j in range(m):
            d_out[j] = d[j]
        for i in range(n):
            s = x[i]
            for j in range(m):
                s += Xd[i, j] * d[j]
            xt[i] = s
        for i in range(p.shape[0]):
            pt[i] = p[i]
        for j in range(m):
            pt[idx[j]] += d[j]
        pred_dist = 0.0
        for i in range(n):
            pred_dist = max(pred_dist, abs(xt[i] - x[i]))
        xp = xt.copy()
        conv, res, _ = newton_core(rhs, jac, has_jac, xt, pt, fset[3], iset[1])
        reason = 0
        if not conv:
            reason = REJ_NEWTON
        else:
            moved = 0.0
            for i in range(n):
                moved = max(moved, abs(xt[i] - xp[i]))
            if moved > max(0.5 * pred_dist, 1e3 * fset[3]):
                reason = REJ_NEWTON
        Wn = 0.0
        if reason == 0:
            okn, Wn, sgnn, _ = point_core(rhs, jac, has_jac, wfun, xt, pt, idx, Jn, Xdn, gn, evn)
            coden, n_realn, growthn = _classify(evn)
            gd = 0.0
            for j in range(m):
                gd += g[j] * d[j]
            if not okn or sgnn != sgn:
                reason = REJ_DET
            elif n_realn > n_real:
                reason = REJ_APERIODIC
            elif growthn > fset[7]:
                reason = REJ_OSC
                info[3] = growthn
            elif Wn > W + 1e-4 * gd:
                reason = REJ_ARMIJO
        info[2] = size
        if reason == 0:
            for i in range(n):
                x[i] = xt[i]
                out_x[n_acc, i] = xt[i]
                out_ev[n_acc, i] = evn[i]
            for i in range(p.shape[0]):
                p[i] = pt[i]
            for j in range(m):
                out_u[n_acc, j] = pt[idx[j]]
                out_g[n_acc, j] = gn[j]
                g[j] = gn[j]
                for i in range(n):
                    Xd[i, j] = Xdn[i, j]
            out_w[n_acc] = Wn
            out_res[n_acc] = res
            W, sgn, n_real, growth = Wn, sgnn, n_realn, growthn
            n_acc += 1
            k *= fset[1]
            rejected = 0
            continue
        info[0] = reason
        if reason == REJ_NEWTON or reason == REJ_DET or reason == REJ_APERIODIC:
            info[1] = rejected
            return RUN_FOLD, n_acc, k
        if reason == REJ_OSC and size <= fset[8]:
            info[1] = rejected
            return RUN_OSC, n_acc, k
        k *= fset[2]
        rejected += 1
        info[1] = rejected
        size = _direction(p, idx, g, rates, lower, upper, k, d, gp)
        if size < fset[9] or rejected > iset[2]:
            info[2] = size
            return RUN_STALLED, n_acc, k


@njit(
    types.Tuple((types.int64, types.int64, types.float64))(
        RHS_TYPE, JAC_TYPE, types.boolean, RHS_TYPE, F64_1D, F64_1D, I64_1D, F64_1D, F64_1D, F64_1D, F64_1D, I64_1D,
        F64_2D, F64_2D, F64_1D, F64_2D, types.complex128[:, ::1], F64_1D, F64_1D, F64_1D
    ),
    cache=True,
)
def descent_entry(rhs, jac, has_jac, wfun, x, p, idx, rates, lower, upper, fset, iset,
                  out_x, out_u, out_w, out_g, out_ev, out_res, info, d_out):
    """Python-callable :func:`descent_core` (explicit signature, cached)."""
    return descent_core(rhs, jac, has_jac, wfun, x, p, idx, rates, lower, upper, fset, iset,
                        out_x, out_u, out_w, out_g, out_ev, out_res, info, d_out)
