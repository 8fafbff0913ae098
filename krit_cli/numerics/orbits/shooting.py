"""Periodic orbits by single and multiple shooting, independent of collocation.

Newton on the K segment-matching conditions phi(T/K; X_k) - X_{k+1 mod K} = 0 plus the
Poincare phase condition <f(X_0^ref), X_0 - X_0^ref> = 0, unknowns X_0..X_{K-1} and T
(Keller 1968; Kuznetsov, *Elements of Applied Bifurcation Theory*, sec. 10.2). The flow and
its derivative come from the classical fixed-step RK4 applied to the state together with
the variational equation Phi' = f_x(x, p) Phi, Phi(0) = I; the monodromy matrix is
M = Phi_{K-1} ... Phi_0 and its eigenvalues are the Floquet multipliers.
"""

import numpy as np
from numba import njit, types

from ..core.derivatives import jacobian
from ..core.signatures import F64_1D, F64_2D, JAC_TYPE, RHS_TYPE


@njit(cache=True)
def flow_variational(rhs, jac, has_jac, x0, p, tau, nsteps, x_out, Phi_out):
    """RK4 over [0, tau] of x' = f(x, p) and Phi' = f_x Phi; results in x_out, Phi_out."""
    n = x0.shape[0]
    h = tau / nsteps
    x = x0.copy()
    Phi = np.eye(n)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    J = np.empty((n, n))
    xt = np.empty(n)
    for _ in range(nsteps):
        rhs(x, p, k1)
        jacobian(rhs, jac, has_jac, x, p, J)
        K1 = J @ Phi
        for a in range(n):
            xt[a] = x[a] + 0.5 * h * k1[a]
        rhs(xt, p, k2)
        jacobian(rhs, jac, has_jac, xt, p, J)
        K2 = J @ (Phi + 0.5 * h * K1)
        for a in range(n):
            xt[a] = x[a] + 0.5 * h * k2[a]
        rhs(xt, p, k3)
        jacobian(rhs, jac, has_jac, xt, p, J)
        K3 = J @ (Phi + 0.5 * h * K2)
        for a in range(n):
            xt[a] = x[a] + h * k3[a]
        rhs(xt, p, k4)
        jacobian(rhs, jac, has_jac, xt, p, J)
        K4 = J @ (Phi + h * K3)
        for a in range(n):
            x[a] += h / 6.0 * (k1[a] + 2.0 * k2[a] + 2.0 * k3[a] + k4[a])
        Phi += h / 6.0 * (K1 + 2.0 * K2 + 2.0 * K3 + K4)
    x_out[:] = x
    Phi_out[:, :] = Phi


@njit(types.float64[:, ::1](RHS_TYPE, F64_1D, F64_1D, types.float64, types.int64, types.int64), cache=True)
def flow_samples(rhs, x0, p, tau, nsteps, every):
    """RK4 trajectory over [0, tau] in ``nsteps`` steps, saving every ``every``-th state."""
    n = x0.shape[0]
    h = tau / nsteps
    nsave = nsteps // every + 1
    out = np.empty((nsave, n))
    x = x0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    out[0, :] = x
    q = 1
    for s in range(nsteps):
        rhs(x, p, k1)
        for a in range(n):
            xt[a] = x[a] + 0.5 * h * k1[a]
        rhs(xt, p, k2)
        for a in range(n):
            xt[a] = x[a] + 0.5 * h * k2[a]
        rhs(xt, p, k3)
        for a in range(n):
            xt[a] = x[a] + h * k3[a]
        rhs(xt, p, k4)
        for a in range(n):
            x[a] += h / 6.0 * (k1[a] + 2.0 * k2[a] + 2.0 * k3[a] + k4[a])
        if (s + 1) % every == 0 and q < nsave:
            out[q, :] = x
            q += 1
    return out


@njit(
    types.int64(RHS_TYPE, JAC_TYPE, types.boolean, F64_2D, F64_1D, F64_1D, types.int64, types.float64,
                types.int64, F64_2D, F64_1D),
    cache=True,
)
def shoot_kernel(rhs, jac, has_jac, X, Tarr, p, nsteps, tol, maxit, M_out, res_out):
    """Multiple-shooting Newton (K = X.shape[0] segments, ``nsteps`` RK4 steps each).

    X (K, n) and Tarr[0] hold the guess and receive the solution; M_out the monodromy
    matrix; res_out[0] the final residual inf-norm, res_out[1] the last update norm.
    Returns the number of Newton iterations, or -1 if Newton failed."""
    K = X.shape[0]
    n = X.shape[1]
    nu = K * n + 1
    fref = np.empty(n)
    xref = X[0].copy()
    rhs(xref, p, fref)
    xe = np.empty(n)
    fe = np.empty(n)
    Phi = np.empty((K, n, n))
    A = np.zeros((nu, nu))
    b = np.zeros(nu)
    last = np.inf
    for it in range(maxit + 1):
        A[:, :] = 0.0
        T = Tarr[0]
        res = 0.0
        for k in range(K):
            flow_variational(rhs, jac, has_jac, X[k].copy(), p, T / K, nsteps, xe, Phi[k])
            rhs(xe, p, fe)
            kn = (k + 1) % K
            for a in range(n):
                g = xe[a] - X[kn, a]
                b[k * n + a] = -g
                res = max(res, abs(g))
                for c in range(n):
                    A[k * n + a, k * n + c] += Phi[k, a, c]
                A[k * n + a, kn * n + a] -= 1.0
                A[k * n + a, K * n] = fe[a] / K
        ph = 0.0
        for a in range(n):
            A[K * n, a] = fref[a]
            ph += fref[a] * (X[0, a] - xref[a])
        b[K * n] = -ph
        res = max(res, abs(ph))
        res_out[0] = res
        if not np.isfinite(res):
            return -1
        if it > 0 and (res <= tol * (1.0 + abs(T)) or last <= tol * 1e-2):
            Mm = np.eye(n)
            for k in range(K):
                Mm = Phi[k] @ Mm
            M_out[:, :] = Mm
            res_out[1] = last
            return it
        if it == maxit:
            break
        du = np.linalg.solve(A, b)
        last = 0.0
        for k in range(K):
            for a in range(n):
                X[k, a] += du[k * n + a]
                last = max(last, abs(du[k * n + a]))
        Tarr[0] += du[K * n]
        last = max(last, abs(du[K * n]))
        if not np.isfinite(last):
            return -1
    return -1


@njit(
    types.void(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, F64_1D, types.float64, types.int64, F64_2D,
               F64_2D),
    cache=True,
)
def variational_samples(rhs, jac, has_jac, x0, v0, p, tau, nsteps, xs, vs):
    """RK4 of x' = f(x), v' = f_x(x) v over [0, tau], sampled at the xs.shape[0] equally
    spaced times (nsteps must be a multiple of xs.shape[0] - 1)."""
    n = x0.shape[0]
    nsave = xs.shape[0]
    every = nsteps // (nsave - 1)
    h = tau / nsteps
    x = x0.copy()
    v = v0.copy()
    xt = np.empty(n)
    vt = np.empty(n)
    k = np.empty((4, n))
    kv = np.empty((4, n))
    J = np.empty((n, n))
    xs[0, :] = x
    vs[0, :] = v
    q = 1
    for s in range(nsteps):
        for stage in range(4):
            c = 0.0 if stage == 0 else (0.5 if stage < 3 else 1.0)
            for a in range(n):
                xt[a] = x[a] + c * h * k[stage - 1, a] if stage > 0 else x[a]
                vt[a] = v[a] + c * h * kv[stage - 1, a] if stage > 0 else v[a]
            rhs(xt, p, k[stage])
            jacobian(rhs, jac, has_jac, xt, p, J)
            for a in range(n):
                acc = 0.0
                for b in range(n):
                    acc += J[a, b] * vt[b]
                kv[stage, a] = acc
        for a in range(n):
            x[a] += h / 6.0 * (k[0, a] + 2.0 * k[1, a] + 2.0 * k[2, a] + k[3, a])
            v[a] += h / 6.0 * (kv[0, a] + 2.0 * kv[1, a] + 2.0 * kv[2, a] + kv[3, a])
        if (s + 1) % every == 0 and q < nsave:
            xs[q, :] = x
            vs[q, :] = v
            q += 1
