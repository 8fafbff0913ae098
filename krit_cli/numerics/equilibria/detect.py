"""Bifurcation test functions, extended defining systems and the first Lyapunov coefficient.

All in numba (cached). Notation: H(u) = F(x, p with p[k] = lambda), u = (x, lambda),
DH = [A | F_lambda], A = dF/dx.

* Hopf test from the eigenvalues l_1..l_n of A (their stability class is
  :func:`krit_cli.numerics.core.stability.stability_class`, one rule for every solver). The Hopf test is
  ``sign(prod_{i<j} (l_i + l_j)) * min_{i<j} |l_i + l_j|`` (the eigenvalue form of the
  bialternate-product determinant det(2A (.) I), Govaerts 2000, sec. 4.4.2, rescaled so it
  neither overflows nor underflows; continuous, same zeros). A zero with the critical pair
  real (l_j = -l_i real, kappa = l_i l_j < 0) is a neutral saddle, not a Hopf point.
* Extended (standard) defining systems, solved by Newton with a finite-difference
  Jacobian (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., sec. 10.2):
    - fold:   F = 0, A v = 0, c^T v = 1                      unknowns (x, lambda, v)      2n+1
    - branch: F + beta psi = 0, DH^T psi = 0, psi^T psi = 1  unknowns (x, lambda, beta, psi) 2n+2
      (a simple branch point is a regular solution with beta = 0; Govaerts 2000, sec. 3.3)
    - Hopf:   F = 0, A q_r + w q_i = 0, A q_i - w q_r = 0, c^H q = 1 (2 real equations)
                                                             unknowns (x, lambda, w, q_r, q_i) 3n+2
* First Lyapunov coefficient by Kuznetsov's projection formula (3rd ed., eq. (3.20) in its
  n-dimensional form, sec. 10.2), with A q = i w q, A^T p = -i w p, <p, q> = 1:
    l1 = Re(<p, C(q,q,qbar)> - 2 <p, B(q, A^-1 B(q,qbar))> + <p, B(qbar, (2 i w I - A)^-1 B(q,q))>) / (2 w).
  B and C are the second and third differentials of F at the Hopf point, by central
  differences of the right-hand side along real directions (polarisation):
    second derivative, 5-point O(h^4) stencil, h = eps^(1/6) s  (~2.5e-3 s),
    third derivative, 6-point O(h^4) stencil,  h = eps^(1/7) s  (~5.8e-3 s),
  s = min_i max(1, |x_i|) / |e_i| along the unit direction e (derivatives.directional_step,
  so badly scaled states keep accurate forms); each balances truncation against rounding at
  about 1e-10 (B) and 1e-9 (C) relative to the size of F's nonlinear terms.
  Normalisation: l1 scales with |q|^2. krit uses <q, q> = 1/2, i.e. x = x0 + 2 Re(z q) with
  |z| the Euclidean amplitude, so that the normal form z' = (mu + i w) z + c |z|^2 z has
  l1 = c / w exactly (Kuznetsov's normal form after the time scaling t -> w t). MATCONT's
  |q| = 1 gives twice this value; the sign (criticality) is the same.
"""

import numpy as np
from numba import njit, types

from ..core.derivatives import FD_STEP, directional_step, jacobian
from ..core.linalg import inf_norm, lu_factor, lu_solve
from ..core.signatures import C128_1D, F64_1D, JAC_TYPE, RHS_TYPE

_EPS = np.finfo(np.float64).eps
H2_STEP = _EPS ** (1.0 / 6.0)
H3_STEP = _EPS ** (1.0 / 7.0)

@njit(cache=True)
def hopf_test(ev):
    """(g, kappa): g = sign(prod_{i<j}(l_i+l_j)) min|l_i+l_j|; kappa = Re(l_i l_j) of the minimising pair.

    kappa > 0 at a zero of g means a Hopf pair (kappa = omega^2), kappa < 0 a neutral saddle.
    For n < 2 there is no pair: g = 1, kappa = 0.
    """
    n = ev.shape[0]
    if n < 2:
        return 1.0, 0.0
    unit = 1.0 + 0.0j
    gmin = np.inf
    kappa = 0.0
    zero = False
    for i in range(n):
        for j in range(i + 1, n):
            s = ev[i] + ev[j]
            a = abs(s)
            if a == 0.0:
                zero = True
            else:
                unit *= s / a
            if a < gmin:
                gmin = a
                kappa = (ev[i] * ev[j]).real
    if zero:
        return 0.0, kappa
    sign = 1.0 if unit.real >= 0.0 else -1.0
    return sign * gmin, kappa


@njit(cache=True)
def param_column(rhs, x, p, k, out, fm):
    """dF/dp_k by central differences (step FD_STEP max(1, |p_k|)) into ``out``; restores p."""
    lam = p[k]
    h = FD_STEP * max(1.0, abs(lam))
    p[k] = lam + h
    rhs(x, p, out)
    p[k] = lam - h
    rhs(x, p, fm)
    p[k] = lam
    for i in range(x.shape[0]):
        out[i] = (out[i] - fm[i]) / (2.0 * h)


@njit(cache=True)
def extended_residual(kind, prob, z, cr, ci, G):
    """Residual G(z) of the extended system of ``kind`` (1 fold, 2 branch point, 3 Hopf; module
    docstring) for the problem record ``prob`` (EqProblem); cr, ci: float64[n] normalisation
    vectors (n states; ignored for kind 2)."""
    rhs, jac, has_jac, k, p = prob.rhs, prob.jac, prob.has_jac, prob.k, prob.p0
    n = cr.shape[0]
    x = z[:n].copy()
    pw = p.copy()
    pw[k] = z[n]
    f = np.empty(n)
    rhs(x, pw, f)
    A = np.empty((n, n))
    jacobian(rhs, jac, has_jac, x, pw, A)
    if kind == 1:
        for i in range(n):
            G[i] = f[i]
            s = 0.0
            for j in range(n):
                s += A[i, j] * z[n + 1 + j]
            G[n + i] = s
        s = 0.0
        for j in range(n):
            s += cr[j] * z[n + 1 + j]
        G[2 * n] = s - 1.0
    elif kind == 2:
        beta = z[n + 1]
        fp = np.empty(n)
        fm = np.empty(n)
        param_column(rhs, x, pw, k, fp, fm)
        for i in range(n):
            G[i] = f[i] + beta * z[n + 2 + i]
        for j in range(n):
            s = 0.0
            for i in range(n):
                s += A[i, j] * z[n + 2 + i]
            G[n + j] = s
        s = 0.0
        nn = 0.0
        for i in range(n):
            s += fp[i] * z[n + 2 + i]
            nn += z[n + 2 + i] ** 2
        G[2 * n] = s
        G[2 * n + 1] = nn - 1.0
    else:
        w = z[n + 1]
        o_r = n + 2
        o_i = 2 * n + 2
        for i in range(n):
            G[i] = f[i]
            sr = 0.0
            si = 0.0
            for j in range(n):
                sr += A[i, j] * z[o_r + j]
                si += A[i, j] * z[o_i + j]
            G[n + i] = sr + w * z[o_i + i]
            G[2 * n + i] = si - w * z[o_r + i]
        s1 = 0.0
        s2 = 0.0
        for j in range(n):
            s1 += cr[j] * z[o_r + j] + ci[j] * z[o_i + j]
            s2 += cr[j] * z[o_i + j] - ci[j] * z[o_r + j]
        G[3 * n] = s1 - 1.0
        G[3 * n + 1] = s2


@njit(cache=True)
def extended_newton(kind, prob, z, cr, ci, tol, max_iter):
    """Newton on the extended system G(z) = 0 of :func:`extended_residual` (central-difference
    Jacobian, step 1e-5 max(1,|z_j|); Kuznetsov 3rd ed., sec. 10.2).

    Updates ``z`` in place; returns (converged, ||G||_inf, iterations). Converged when two
    successive updates are below ``tol`` (relative to max(1, ||z||_inf)).
    """
    small = False
    m = z.shape[0]
    G = np.empty(m)
    Gp = np.empty(m)
    Gm = np.empty(m)
    Jg = np.empty((m, m))
    piv = np.empty(m, dtype=np.int64)
    zw = z.copy()
    res = np.inf
    for it in range(1, max_iter + 1):
        extended_residual(kind, prob, z, cr, ci, G)
        res = inf_norm(G)
        if not np.isfinite(res):
            return False, res, it
        for j in range(m):
            h = 1e-5 * max(1.0, abs(z[j]))
            zw[j] = z[j] + h
            extended_residual(kind, prob, zw, cr, ci, Gp)
            zw[j] = z[j] - h
            extended_residual(kind, prob, zw, cr, ci, Gm)
            zw[j] = z[j]
            for i in range(m):
                Jg[i, j] = (Gp[i] - Gm[i]) / (2.0 * h)
        if lu_factor(Jg, piv) == 0:
            return False, res, it
        dz = -G
        lu_solve(Jg, piv, dz)
        for j in range(m):
            z[j] += dz[j]
            zw[j] = z[j]
        step = inf_norm(dz)
        if not np.isfinite(step):
            return False, res, it
        if step <= tol * max(1.0, inf_norm(z)):
            if small:
                extended_residual(kind, prob, z, cr, ci, G)
                return True, inf_norm(G), it
            small = True  # one more step: the error after it is far below tol
    return False, res, max_iter


# ---------------------------------------------------------------- multilinear forms


_D2_OFFS = (-2.0, -1.0, 0.0, 1.0, 2.0)
_D2_COEF = (-1.0, 16.0, -30.0, 16.0, -1.0)  # / 12 h^2: 5-point second derivative, O(h^4)
_D3_OFFS = (-3.0, -2.0, -1.0, 1.0, 2.0, 3.0)
_D3_COEF = (0.125, -1.0, 1.625, -1.625, 1.0, -0.125)  # / h^3: 6-point third derivative, O(h^4)


@njit(cache=True)
def _dstencil(rhs, x, p, u, out, xw, fw, step, offs, coef, order, denom):
    """d^order/dt^order F(x + t u) at t = 0 into ``out``: sum_m coef_m F(x + offs_m h u/|u|) |u|^order
    / (denom h^order), h = directional_step(step, x, u)."""
    n = x.shape[0]
    nu = 0.0
    for i in range(n):
        nu += u[i] * u[i]
    nu = np.sqrt(nu)
    if nu == 0.0:
        out[:] = 0.0
        return
    h = directional_step(step, x, u)
    out[:] = 0.0
    for m in range(len(offs)):
        for i in range(n):
            xw[i] = x[i] + offs[m] * h * u[i] / nu
        rhs(xw, p, fw)
        for i in range(n):
            out[i] += coef[m] * fw[i]
    sc = 1.0
    for _ in range(order):
        sc *= nu / h
    sc /= denom
    for i in range(n):
        out[i] *= sc


@njit(cache=True)
def _d2(rhs, x, p, u, out, xw, fw):
    """d^2/dt^2 F(x + t u) at t = 0 (5-point stencil, O(h^4), h = eps^(1/6) s), into ``out``."""
    _dstencil(rhs, x, p, u, out, xw, fw, H2_STEP, _D2_OFFS, _D2_COEF, 2, 12.0)


@njit(cache=True)
def _d3(rhs, x, p, u, out, xw, fw):
    """d^3/dt^3 F(x + t u) at t = 0 (6-point stencil, O(h^4), h = eps^(1/7) s), into ``out``."""
    _dstencil(rhs, x, p, u, out, xw, fw, H3_STEP, _D3_OFFS, _D3_COEF, 3, 1.0)


@njit(cache=True)
def bilinear(rhs, x, p, u, v, out):
    """B(u, v) = D^2 F(x)[u, v] for real u, v by polarisation (D2(u+v) - D2(u-v)) / 4."""
    n = x.shape[0]
    xw = np.empty(n)
    fw = np.empty(n)
    a = np.empty(n)
    b = np.empty(n)
    w = np.empty(n)
    for i in range(n):
        w[i] = u[i] + v[i]
    _d2(rhs, x, p, w, a, xw, fw)
    for i in range(n):
        w[i] = u[i] - v[i]
    _d2(rhs, x, p, w, b, xw, fw)
    for i in range(n):
        out[i] = 0.25 * (a[i] - b[i])


@njit(cache=True)
def _bc(rhs, x, p, u, v):
    """B(u, v) for complex u, v (bilinear, no conjugation)."""
    n = x.shape[0]
    ur = u.real.copy()
    ui = u.imag.copy()
    vr = v.real.copy()
    vi = v.imag.copy()
    t1 = np.empty(n)
    t2 = np.empty(n)
    t3 = np.empty(n)
    t4 = np.empty(n)
    bilinear(rhs, x, p, ur, vr, t1)
    bilinear(rhs, x, p, ui, vi, t2)
    bilinear(rhs, x, p, ur, vi, t3)
    bilinear(rhs, x, p, ui, vr, t4)
    out = np.empty(n, dtype=np.complex128)
    for i in range(n):
        out[i] = (t1[i] - t2[i]) + 1j * (t3[i] + t4[i])
    return out


@njit(cache=True)
def _cdot(a, b):
    """<a, b> = sum conj(a_i) b_i."""
    s = 0.0 + 0.0j
    for i in range(a.shape[0]):
        s += np.conj(a[i]) * b[i]
    return s


@njit(cache=True)
def lyapunov_coefficient(rhs, A, x, p, omega, q, padj):
    """First Lyapunov coefficient l1 at the Hopf point x with Jacobian ``A`` (module docstring).

    ``q`` and ``padj`` are normalised here (<q, q> = 1/2, <p, q> = 1). NaN if a solve fails.
    """
    n = x.shape[0]
    nq = _cdot(q, q).real
    if not (nq > 0.0):
        return np.nan
    qn = q / np.sqrt(2.0 * nq)
    c = _cdot(padj, qn)
    if c == 0.0:
        return np.nan
    pn = padj / np.conj(c)
    a = qn.real.copy()
    b = qn.imag.copy()
    xw = np.empty(n)
    fw = np.empty(n)
    aaa = np.empty(n)
    bbb = np.empty(n)
    spl = np.empty(n)
    smi = np.empty(n)
    _d3(rhs, x, p, a, aaa, xw, fw)
    _d3(rhs, x, p, b, bbb, xw, fw)
    w = a + b
    _d3(rhs, x, p, w, spl, xw, fw)
    w = a - b
    _d3(rhs, x, p, w, smi, xw, fw)
    Cqqc = np.empty(n, dtype=np.complex128)
    for i in range(n):
        abb = (spl[i] + smi[i] - 2.0 * aaa[i]) / 6.0
        aab = (spl[i] - smi[i] - 2.0 * bbb[i]) / 6.0
        Cqqc[i] = (aaa[i] + abb) + 1j * (aab + bbb[i])
    qc = np.conj(qn)
    Bqqc = _bc(rhs, x, p, qn, qc)
    Bqq = _bc(rhs, x, p, qn, qn)
    # r = A^-1 B(q, qbar)  (real system: B(q, qbar) is real)
    LU = A.copy()
    piv = np.empty(n, dtype=np.int64)
    if lu_factor(LU, piv) == 0:
        return np.nan
    r = Bqqc.real.copy()
    lu_solve(LU, piv, r)
    rc = r.astype(np.complex128)
    # s = (2 i w I - A)^-1 B(q, q)
    M = np.empty((n, n), dtype=np.complex128)
    for i in range(n):
        for j in range(n):
            M[i, j] = -A[i, j]
        M[i, i] += 2.0j * omega
    if lu_factor(M, piv) == 0:
        return np.nan
    s = Bqq.copy()
    lu_solve(M, piv, s)
    t = _cdot(pn, Cqqc) - 2.0 * _cdot(pn, _bc(rhs, x, p, qn, rc)) + _cdot(pn, _bc(rhs, x, p, qc, s))
    return t.real / (2.0 * omega)


@njit(cache=True)
def lyapunov_core(rhs, jac, has_jac, x, p, omega, q, padj):
    """:func:`lyapunov_coefficient` with the Jacobian evaluated at (x, p)."""
    n = x.shape[0]
    A = np.empty((n, n))
    jacobian(rhs, jac, has_jac, x, p, A)
    return lyapunov_coefficient(rhs, A, x, p, omega, q, padj)


@njit(
    types.float64(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, types.float64, C128_1D, C128_1D),
    cache=True,
)
def lyapunov_entry(rhs, jac, has_jac, x, p, omega, q, padj):
    """Python-callable :func:`lyapunov_core` (explicit signature, cached)."""
    return lyapunov_core(rhs, jac, has_jac, x, p, omega, q, padj)


def first_lyapunov(funcs, x, p, omega, q, padj) -> float:
    """l1 at a Hopf point (x, p) with frequency ``omega``, eigenvectors ``q`` (A q = i w q), ``padj`` (A^T p = -i w p)."""
    return float(
        lyapunov_entry(
            funcs.rhs,
            funcs.jac,
            bool(funcs.has_jac),
            np.ascontiguousarray(x, dtype=np.float64),
            np.ascontiguousarray(p, dtype=np.float64),
            float(omega),
            np.ascontiguousarray(q, dtype=np.complex128),
            np.ascontiguousarray(padj, dtype=np.complex128),
        )
    )
