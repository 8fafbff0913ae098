"""Numba kernels of the trajectory integrator (see :mod:`krit_cli.numerics.trajectories.integrate`).

* ``dopri5``: explicit Dormand-Prince 5(4), FSAL, with the 4th-order continuous
  extension (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., sec. II.4-II.6,
  the coefficients of their code DOPRI5), step control with safety 0.9 and the
  PI (Lund-stabilised) controller of DOPRI5 (beta = 0.04).
* ``rodas4``: the L-stable, stiffly accurate Rosenbrock method RODAS4 of order 4 with an
  embedded order-3 estimate (Hairer & Wanner, *Solving ODEs II*, 2nd ed., sec. IV.7,
  the coefficients of Hairer's code RODAS, in the transformed variables u_i);
  autonomous form (the models are f(x, p)); dense output by cubic Hermite interpolation
  (order 3) from (x0, f0, x1, f1), f1 being the next step's first stage anyway.

Everything a trajectory can do is in :func:`solve_core`: output at requested times,
secant-plane crossings (located on the dense output by the Illinois method), a
user region function g(x, p) < 0, attractor neighbourhoods (ellipsoids checked at step
ends, secant-plane discs checked at located crossings), divergence and limits.
"""

import numpy as np
from numba import njit, prange, types

from ..core.derivatives import fd_jacobian_forward
from ..core.linalg import lu_factor, lu_solve
from ..core.signatures import F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE

F64_3D = types.float64[:, :, ::1]

#: g(x, p) -> float, negative inside a region (user "entering a region" event).
REGION_SIG = types.float64(F64_1D, F64_1D)
REGION_TYPE = types.FunctionType(REGION_SIG)

# ---- status codes (per trajectory) -------------------------------------------------------
T_END = 0  # reached t_end (never entered a stop region: "unresolved" for a basin)
ENTERED = 1  # entered a stop region; `attractor` tells which
DIVERGED = 2  # |x_i| > bound or non-finite state
STEP_TOO_SMALL = 3  # |h| fell below 10 eps max(1, |t|)
MAX_STEPS = 4  # max_steps step attempts used
EVENT = 5  # a terminal secant-plane event reached its count
NONFINITE = 6  # step too small after non-finite right-hand side values

METHOD_DOPRI5 = 0
METHOD_RODAS4 = 1

# iopt layout
IO_METHOD = 0
IO_MAX_STEPS = 1
IO_STORE_STEPS = 2
IO_USE_REGION = 3
IO_SEC_HITS = 4
IO_FIXED = 5
IO_LEN = 6
# fopt layout
FO_RTOL = 0
FO_ATOL = 1
FO_H0 = 2
FO_HMAX = 3
FO_BOUND = 4
FO_BETA = 5
FO_LEN = 6
# stats layout
ST_NRHS = 0
ST_NSTEPS = 1
ST_NREJ = 2
ST_NJAC = 3
ST_NOUT = 4
ST_NEV = 5  # events recorded
ST_NEV_ALL = 6  # events found (may exceed the capacity)
ST_LEN = 7

_EPS = np.finfo(np.float64).eps

# ---- Dormand-Prince 5(4) (HNW I, table 5.2 and the DOPRI5 dense output) -----------------
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
A71, A73, A74, A75, A76 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4, E5, E6, E7 = (
    71.0 / 57600.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
)
D1 = -12715105075.0 / 11282082432.0
D3 = 87487479700.0 / 32700410799.0
D4 = -10690763975.0 / 1880347072.0
D5 = 701980252875.0 / 199316789632.0
D6 = -1453857185.0 / 822651844.0
D7 = 69997945.0 / 29380423.0

# ---- RODAS4 (HW II sec. IV.7; gamma = 1/4; u-form: (I/(h gamma) - J) u_i = f(x + sum a_ij u_j)
#      + sum c_ij u_j / h; x1 = x + sum m_i u_i; error estimate u_6) ------------------------
ROS_GAMMA = 0.25
ROS_A = np.zeros((6, 6))
ROS_A[1, 0] = 1.544
ROS_A[2, 0] = 0.9466785280815826
ROS_A[2, 1] = 0.2557011698983284
ROS_A[3, 0] = 3.314825187068521
ROS_A[3, 1] = 2.896124015972201
ROS_A[3, 2] = 0.9986419139977817
ROS_A[4, 0] = 1.221224509226641
ROS_A[4, 1] = 6.019134481288629
ROS_A[4, 2] = 12.53708332932087
ROS_A[4, 3] = -0.6878860361058950
ROS_A[5, :4] = ROS_A[4, :4]
ROS_A[5, 4] = 1.0
ROS_C = np.zeros((6, 6))
ROS_C[1, 0] = -5.6688
ROS_C[2, 0] = -2.430093356833875
ROS_C[2, 1] = -0.2063599157091915
ROS_C[3, 0] = -0.1073529058151375
ROS_C[3, 1] = -9.594562251023355
ROS_C[3, 2] = -20.47028614809616
ROS_C[4, 0] = 7.496443313967647
ROS_C[4, 1] = -10.24680431464352
ROS_C[4, 2] = -33.99990352819905
ROS_C[4, 3] = 11.70890893206160
ROS_C[5, 0] = 8.083246795921522
ROS_C[5, 1] = -7.981132988064893
ROS_C[5, 2] = -31.52159432874371
ROS_C[5, 3] = 16.31930543123136
ROS_C[5, 4] = -6.058818238834054


@njit(REGION_SIG, cache=True)
def no_region(x, p):
    """Placeholder region function (never entered)."""
    return 1.0


# ---- small helpers ----------------------------------------------------------------------
@njit(cache=True)
def _err_norm(e, x0, x1, rtol, atol):
    """RMS norm of e scaled by atol + rtol max(|x0|, |x1|) (HNW I eq. (4.11))."""
    n = e.shape[0]
    s = 0.0
    for i in range(n):
        sc = atol + rtol * max(abs(x0[i]), abs(x1[i]))
        r = e[i] / sc
        s += r * r
    return np.sqrt(s / n)


@njit(cache=True)
def _initial_step(rhs, x0, f0, p, t0, t1, order, rtol, atol, hmax, work, fwork):
    """Starting step of HNW I sec. II.4 (algorithm 'hinit'); one rhs call."""
    n = x0.shape[0]
    dnf = 0.0
    dny = 0.0
    for i in range(n):
        sk = atol + rtol * abs(x0[i])
        dnf += (f0[i] / sk) ** 2
        dny += (x0[i] / sk) ** 2
    if dnf <= 1e-10 or dny <= 1e-10:
        h = 1e-6
    else:
        h = 0.01 * np.sqrt(dny / dnf)
    h = min(h, hmax, abs(t1 - t0))
    for i in range(n):
        work[i] = x0[i] + h * f0[i] * (1.0 if t1 >= t0 else -1.0)
    rhs(work, p, fwork)
    der2 = 0.0
    for i in range(n):
        sk = atol + rtol * abs(x0[i])
        der2 += ((fwork[i] - f0[i]) / sk) ** 2
    der2 = np.sqrt(der2) / h
    der12 = max(abs(der2), np.sqrt(dnf))
    if not np.isfinite(der12):
        h1 = h * 1e-3
    elif der12 <= 1e-15:
        h1 = max(1e-6, abs(h) * 1e-3)
    else:
        h1 = (0.01 / der12) ** (1.0 / order)
    return min(100.0 * h, h1, hmax, abs(t1 - t0))


@njit(cache=True)
def dense_eval(rc, theta, out):
    """Continuous extension y(t_old + theta h) = rc0 + th (rc1 + th1 (rc2 + th (rc3 + th1 rc4)))."""
    n = out.shape[0]
    th1 = 1.0 - theta
    for i in range(n):
        out[i] = rc[0, i] + theta * (rc[1, i] + th1 * (rc[2, i] + theta * (rc[3, i] + th1 * rc[4, i])))


# ---- one step of each method ------------------------------------------------------------
@njit(cache=True)
def _dopri5_step(rhs, x, p, h, k1, k2, k3, k4, k5, k6, k7, y, x1, e):
    """One DOPRI5 step from x with k1 = f(x); writes x1, k2..k7 (k7 = f(x1)) and the error e."""
    n = x.shape[0]
    for i in range(n):
        y[i] = x[i] + h * A21 * k1[i]
    rhs(y, p, k2)
    for i in range(n):
        y[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i])
    rhs(y, p, k3)
    for i in range(n):
        y[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
    rhs(y, p, k4)
    for i in range(n):
        y[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
    rhs(y, p, k5)
    for i in range(n):
        y[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i])
    rhs(y, p, k6)
    for i in range(n):
        x1[i] = x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i])
    rhs(x1, p, k7)
    for i in range(n):
        e[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])


@njit(cache=True)
def _dopri5_dense(x, x1, k1, k3, k4, k5, k6, k7, h, rc):
    """Coefficients of the DOPRI5 continuous extension (order 4) on the step x -> x1."""
    n = x.shape[0]
    for i in range(n):
        dy = x1[i] - x[i]
        bspl = h * k1[i] - dy
        rc[0, i] = x[i]
        rc[1, i] = dy
        rc[2, i] = bspl
        rc[3, i] = dy - h * k7[i] - bspl
        rc[4, i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i])


@njit(cache=True)
def _hermite_dense(x, x1, f0, f1, h, rc):
    """Cubic Hermite interpolant in the same form as the DOPRI5 extension (rc[4] = 0)."""
    n = x.shape[0]
    for i in range(n):
        dy = x1[i] - x[i]
        bspl = h * f0[i] - dy
        rc[0, i] = x[i]
        rc[1, i] = dy
        rc[2, i] = bspl
        rc[3, i] = dy - h * f1[i] - bspl
        rc[4, i] = 0.0


@njit(cache=True)
def _rodas4_step(rhs, x, f0, p, h, J, E, piv, U, y, ftmp, x1):
    """One RODAS4 step with J = df/dx(x) and f0 = f(x); x1 and U[5] (= error estimate).

    Returns False when I/(h gamma) - J is singular.
    """
    n = x.shape[0]
    fac = 1.0 / (h * ROS_GAMMA)
    for i in range(n):
        for j in range(n):
            E[i, j] = -J[i, j]
        E[i, i] += fac
    if lu_factor(E, piv) == 0:
        return False
    for i in range(n):
        U[0, i] = f0[i]
    lu_solve(E, piv, U[0])
    inv_h = 1.0 / h
    for s in range(1, 6):
        for i in range(n):
            acc = x[i]
            for j in range(s):
                acc += ROS_A[s, j] * U[j, i]
            y[i] = acc
        rhs(y, p, ftmp)
        for i in range(n):
            acc = ftmp[i]
            for j in range(s):
                acc += ROS_C[s, j] * inv_h * U[j, i]
            U[s, i] = acc
        lu_solve(E, piv, U[s])
    for i in range(n):
        x1[i] = y[i] + U[5, i]
    return True


# ---- event helpers ----------------------------------------------------------------------
@njit(cache=True)
def _plane_value(normal, point, x):
    s = 0.0
    for i in range(x.shape[0]):
        s += normal[i] * (x[i] - point[i])
    return s


@njit(cache=True)
def _crossed(s0, s1, direction):
    """Sign change of s over a step in the requested direction (+1: - to +, -1: + to -, 0: any)."""
    if direction >= 0 and s0 < 0.0 and s1 >= 0.0:
        return True
    if direction <= 0 and s0 > 0.0 and s1 <= 0.0:
        return True
    return False


@njit(cache=True)
def _locate_on_dense(rc, fa, fb, tol_theta, y, on_plane, normal, point, region, p):
    """Root theta in (0, 1] of s(y(theta)) by the Illinois method on the dense output; s is the
    plane function n.(y - x0) when ``on_plane``, else the region function g(y, p). The bracket
    s(0) = fa, s(1) = fb has a sign change; returns its right end (an exact plane root at once)."""
    a, b = 0.0, 1.0
    side = 0
    for _ in range(200):
        if b - a <= tol_theta:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (c > a and c < b):
            c = 0.5 * (a + b)
        dense_eval(rc, c, y)
        fc = _plane_value(normal, point, y) if on_plane else region(y, p)
        if on_plane and fc == 0.0:
            return c
        if (fc < 0.0) == (fa < 0.0):
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
    return b


@njit(cache=True)
def _in_ellipsoid(x, c, P, level, d):
    """(x - c)^T P (x - c) < level."""
    n = x.shape[0]
    for i in range(n):
        d[i] = x[i] - c[i]
    q = 0.0
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += P[i, j] * d[j]
        q += d[i] * s
    return q < level


@njit(cache=True)
def _which_ellipsoid(x, ell_c, ell_P, ell_lvl, d):
    for k in range(ell_c.shape[0]):
        if _in_ellipsoid(x, ell_c[k], ell_P[k], ell_lvl[k], d):
            return k
    return -1


@njit(cache=True)
def _bad_state(x, bound):
    for i in range(x.shape[0]):
        if not (abs(x[i]) <= bound):  # also catches NaN
            return True
    return False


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


# ---- Python-callable entry points (explicit signatures, cached) -------------------------
_COMMON_ARGS = (
    F64_2D,  # pl_normal
    F64_2D,  # pl_point
    I64_1D,  # pl_dir
    I64_1D,  # pl_term
    F64_2D,  # ell_c
    F64_3D,  # ell_P
    F64_1D,  # ell_lvl
    F64_2D,  # sec_point
    F64_2D,  # sec_normal
    F64_1D,  # sec_radius
    I64_1D,  # sec_dir
)

SINGLE_SIG = types.Tuple((types.int64, types.int64, types.float64, F64_1D, F64_2D))(
    RHS_TYPE,
    JAC_TYPE,
    types.boolean,
    REGION_TYPE,
    F64_1D,  # x0
    F64_1D,  # p
    types.float64,  # t0
    types.float64,  # t1
    I64_1D,  # iopt
    F64_1D,  # fopt
    F64_1D,  # t_eval
    *_COMMON_ARGS,
    F64_1D,  # out_t
    F64_2D,  # out_x
    F64_1D,  # ev_t
    F64_2D,  # ev_x
    I64_1D,  # ev_id
    F64_1D,  # x_end
    I64_1D,  # stats
)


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


ENSEMBLE_SIG = types.void(
    RHS_TYPE,
    JAC_TYPE,
    types.boolean,
    REGION_TYPE,
    F64_2D,  # X0 (N, n)
    F64_1D,  # p
    types.float64,  # t0
    types.float64,  # t1
    I64_1D,  # iopt
    F64_1D,  # fopt
    *_COMMON_ARGS,
    F64_2D,  # X_end (N, n)
    F64_1D,  # t_end (N,)
    I64_1D,  # status (N,)
    I64_1D,  # attractor (N,)
    types.int64[:, ::1],  # stats (N, ST_LEN)
)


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
