"""Fold of cycles (LPC) curves in two parameters on the orthogonal-collocation discretisation.

Discretisation as :mod:`krit_cli.numerics.orbits.collocation` (time scaled to [0, 1], x' = T f(x, p),
N mesh intervals with m Gauss points, node values U (N m + 1, n)); the mesh is that of the start
orbit and stays fixed along the curve. Phi(U, T, p) = 0 collects the collocation equations, the
periodicity x(1) = x(0) and the integral phase condition int_0^1 <x, x_prev'> dt = 0 against the
previous curve point; u = (U, T) is square in Phi.

Defining system (minimally augmented; Doedel, Govaerts & Kuznetsov, SIAM J. Numer. Anal. 41,
2003; Govaerts, Kuznetsov & Dhooge, SIAM J. Sci. Comput. 27, 2005): unknowns z = (u, a, b) with
a = p[ia], b = p[ib],

    Phi(u, a, b) = 0,      g(u, a, b) = 0,

where g is the a-component of the solution of the bordered system

    [ Phi_u  Phi_a ] [ v   ]   [ 0 ]
    [   c^T        ] [ v_a ] = [ 1 ],         g = v_a,

with c the one-parameter tangent at the previous point (fixed during a step). The matrix A on the
left is the Jacobian of one-parameter orbit continuation in a, regular at a nondegenerate LPC
(where Phi_u is singular, v is its null vector and v_a = 0). Its gradient is
g_z = -psi^T (Phi_(u,a))_z v with A^T [psi; .] = e_a, evaluated as the forward difference of
Phi_z^T psi along (v, v_a, 0) (relative step ``fd_rel`` per component; g_z only steers Newton:
the converged point solves g = 0 with g itself computed exactly). A Newton step eliminates (u, a) with three solves by A
(right-hand sides -Phi, -Phi_b, e_last) and one transposed solve, leaving a 2 x 2 system in
(delta b, c^T delta(u, a)) with the g row and the pseudo-arclength row.

Linear algebra: A is sparse (almost block diagonal, a dense period column, dense phase and
border rows) and factored by SuperLU (scipy.sparse.linalg.splu) with COLAMD ordering; the
dense rows are scaled down so that partial pivoting eliminates them last, which keeps the fill,
and the cost of a step, linear in N (measured by benchmarks/bench_curves.py). The assembly of
Phi and its Jacobian is a cached numba kernel.

Cusp of cycles (CPC): where the fold of the one-parameter family degenerates, i.e. the quadratic
coefficient psi^T Phi_(u,a)(u,a)[v, v] of the fold vanishes (the analogue of the cusp test
w^T f_xx[v, v] of equilibria; Kuznetsov, *Elements of Applied Bifurcation Theory*, sec. 8.3;
MATCONT's CPC test on LPC curves). Since g_z = -psi^T Phi_(u,a)z[v, .], the test function is
tau = -g_(u,a) . v / |v|^2, a by-product of the tangent. A sign change between two points is
located by regula falsi (Illinois) in the arclength from the earlier point, each trial corrected
by the LPC Newton; the curve goes on through it (smooth in (u, a, b); its (a, b) trace has a cusp).

Ends: the curve leaves the (a, b) window; the cycle amplitude falls below ``amplitude_min``, or
the profile passes through zero amplitude between two points (its deviation from the mean turns
against that of the previous point): the LPC curve ends at a generalised Hopf (Bautin) point of
the Hopf curve, located by quadratic extrapolation of (a, b) in amplitude^2 to zero amplitude
from the last three points; the period
exceeds ``period_max`` (approach to a homoclinic orbit); the corrector fails at ``ds_min``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, types

from ..core.derivatives import FD_STEP, jacobian
from ..core.signatures import F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE
from ..orbits import collocation as col

_ASSEMBLE_SIG = types.int64(RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_2D, types.float64, F64_1D, types.int64,
                            types.int64, F64_2D, F64_2D, F64_2D, F64_1D, I64_1D, I64_1D, F64_1D, types.boolean)


@njit(_ASSEMBLE_SIG, cache=True)
def assemble_phi(rhs, jac, has_jac, mesh, U, T, p, ia, ib, L, D, phw, F, rows, cols, vals, with_jac):
    """Residual F = Phi(U, T, p) (length (N m + 1) n + 1) and, with ``with_jac``, the triplets
    (rows, cols, vals) of its Jacobian in the columns (U flattened, T, p[ia], p[ib]).

    Collocation row (interval j, Gauss point k, component a):
    sum_i D[k, i] U[j m + i, a] / h_j - T f_a(sum_i L[k, i] U[j m + i], p); then periodicity
    U[N m] - U[0]; then the phase row sum phw * U (weights from collocation.border_rows).
    df/dp by central differences. Returns the number of triplets."""
    N = mesh.shape[0] - 1
    n = U.shape[1]
    m = L.shape[0]
    m1 = m + 1
    nU = (N * m + 1) * n
    cT = nU
    ca = nU + 1
    cb = nU + 2
    xk = np.empty(n)
    fk = np.empty(n)
    fpa = np.empty(n)
    fpb = np.empty(n)
    fm = np.empty(n)
    Jk = np.empty((n, n))
    pp = p.copy()
    ha = FD_STEP * max(1.0, abs(p[ia]))
    hb = FD_STEP * max(1.0, abs(p[ib]))
    q = 0
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        base = j * m
        for k in range(m):
            for a in range(n):
                v = 0.0
                for i in range(m1):
                    v += L[k, i] * U[base + i, a]
                xk[a] = v
            rhs(xk, pp, fk)
            if with_jac:
                jacobian(rhs, jac, has_jac, xk, pp, Jk)
                pp[ia] = p[ia] + ha
                rhs(xk, pp, fpa)
                pp[ia] = p[ia] - ha
                rhs(xk, pp, fm)
                pp[ia] = p[ia]
                for a in range(n):
                    fpa[a] = (fpa[a] - fm[a]) / (2.0 * ha)
                pp[ib] = p[ib] + hb
                rhs(xk, pp, fpb)
                pp[ib] = p[ib] - hb
                rhs(xk, pp, fm)
                pp[ib] = p[ib]
                for a in range(n):
                    fpb[a] = (fpb[a] - fm[a]) / (2.0 * hb)
            for a in range(n):
                row = (base + k) * n + a
                dv = 0.0
                for i in range(m1):
                    dv += D[k, i] * U[base + i, a]
                F[row] = dv / h - T * fk[a]
                if with_jac:
                    for i in range(m1):
                        for b in range(n):
                            val = -T * L[k, i] * Jk[a, b]
                            if b == a:
                                val += D[k, i] / h
                            rows[q] = row
                            cols[q] = (base + i) * n + b
                            vals[q] = val
                            q += 1
                    rows[q] = row
                    cols[q] = cT
                    vals[q] = -fk[a]
                    q += 1
                    rows[q] = row
                    cols[q] = ca
                    vals[q] = -T * fpa[a]
                    q += 1
                    rows[q] = row
                    cols[q] = cb
                    vals[q] = -T * fpb[a]
                    q += 1
    for a in range(n):
        row = N * m * n + a
        F[row] = U[N * m, a] - U[0, a]
        if with_jac:
            rows[q] = row
            cols[q] = N * m * n + a
            vals[q] = 1.0
            q += 1
            rows[q] = row
            cols[q] = a
            vals[q] = -1.0
            q += 1
    row = nU
    s = 0.0
    for r in range(N * m + 1):
        for a in range(n):
            s += phw[r, a] * U[r, a]
            if with_jac:
                rows[q] = row
                cols[q] = r * n + a
                vals[q] = phw[r, a]
                q += 1
    F[row] = s
    return q


@dataclass
class LPCSettings:
    """Controls of the LPC-curve continuation (internal units; the arclength norm is
    sqrt(int_0^1 |dx|^2 dt + da^2 + db^2), T excluded as in AUTO)."""

    ds: float = 0.02
    ds_min: float = 1e-6
    ds_max: float = 0.1
    max_points: int = 300
    newton_tol: float = 1e-10  # on |Phi|_inf (rows of state a relative to 1 + max|x_a|), |g|, and the update
    #                            (relative to 1 + |z|_inf)
    max_newton_iter: int = 10
    pa_min: float = -np.inf
    pa_max: float = np.inf
    pb_min: float = -np.inf
    pb_max: float = np.inf
    amplitude_min: float = 1e-3  # max over the states of max - min: below it the curve ends (GH)
    period_max: float = 1e3  # above it the curve ends (homoclinic approach)
    step_growth: float = 1.3
    fd_rel: float = 1e-6  # relative step of the directional difference in g_z


@dataclass
class LPCPoint:
    U: np.ndarray  # (N m + 1, n) node values
    T: float
    pa: float
    pb: float
    g: float  # test function at the converged point (~0)
    residual: float  # scaled residual (see _System.scaled)
    iterations: int
    cpc: float = np.nan  # cusp-of-cycles test function tau (module doc)

    @property
    def amplitude(self) -> float:
        return float(np.max(self.U.max(axis=0) - self.U.min(axis=0)))


@dataclass
class LPCCurve:
    """An LPC curve (one direction). ``end`` in {"left_plane", "gh", "homoclinic", "closed",
    "max_points", "stopped_early", "start_failed"}; ``gh`` the extrapolated GH point (a, b)."""

    ia: int
    ib: int
    mesh: np.ndarray
    ncol: int
    points: list[LPCPoint]
    end: str
    message: str
    gh: tuple | None = None
    p: np.ndarray | None = None
    factorizations: int = 0
    steps_timed: list = field(default_factory=list)
    special: list = field(default_factory=list)  # CPC points (LPCSpecial), the curve goes on through them

    @property
    def pa(self) -> np.ndarray:
        return np.array([q.pa for q in self.points])

    @property
    def pb(self) -> np.ndarray:
        return np.array([q.pb for q in self.points])

    @property
    def periods(self) -> np.ndarray:
        return np.array([q.T for q in self.points])

    @property
    def n_points(self) -> int:
        return len(self.points)


class _System:
    """Phi, its sparse Jacobian and the bordered solves at one point z = (U flat, T, a, b)."""

    def __init__(self, funcs, mesh, ncol, n, p, ia, ib):
        _, w, L, D, _ = col.collocation_matrices(ncol)
        self.funcs, self.mesh, self.ncol, self.n = funcs, np.ascontiguousarray(mesh, dtype=np.float64), ncol, n
        self.L, self.D, self.w = L, D, w
        self.p = np.array(p, dtype=np.float64)
        self.ia, self.ib = int(ia), int(ib)
        N = self.mesh.shape[0] - 1
        self.N, self.m = N, ncol
        self.nnodes = N * ncol + 1
        self.nU = self.nnodes * n
        self.Nu = self.nU + 1  # rows of Phi = unknowns (U, T)
        cap = N * ncol * n * ((ncol + 1) * n + 3) + 2 * n + self.nU
        self.rows = np.zeros(cap, dtype=np.int64)
        self.cols = np.zeros(cap, dtype=np.int64)
        self.vals = np.zeros(cap)
        self.phw = np.zeros((self.nnodes, n))
        self.factorizations = 0
        # arclength weights: int_0^1 |x|^2 dt by node weights (trapezoid-like: h_j / m per node)
        wn = np.zeros(self.nnodes)
        for j in range(N):
            h = self.mesh[j + 1] - self.mesh[j]
            wn[j * ncol: (j + 1) * ncol + 1] += h / ncol * np.r_[0.5, np.ones(ncol - 1), 0.5]
        self.W = np.concatenate([np.repeat(wn, n), [0.0, 1.0, 1.0]])

    def scaled(self, F, z) -> float:
        """max |F| with the rows of state a divided by 1 + max_t |x_a| (the rounding floor of a
        row grows with the size of its state: a thrust of 4e4 N beside angles in rad)."""
        U = z[: self.nU].reshape(self.nnodes, self.n)
        sc = 1.0 + np.abs(U).max(axis=0)
        r = np.abs(F[: self.nU]).reshape(self.nnodes, self.n) / sc
        return float(max(r.max(), abs(F[self.nU])))

    def set_phase_reference(self, Uprev):
        bUo = np.zeros((2, self.nnodes, self.n))
        col.border_rows(self.mesh, np.ascontiguousarray(Uprev), np.zeros_like(Uprev), self.L, self.D, self.w, bUo)
        self.phw[:, :] = bUo[0]

    def split(self, z):
        U = np.ascontiguousarray(z[: self.nU].reshape(self.nnodes, self.n))
        p = self.p.copy()
        p[self.ia], p[self.ib] = z[self.nU + 1], z[self.nU + 2]
        return U, float(z[self.nU]), p

    def phi(self, z, with_jac=True):
        """Phi at z and, with ``with_jac``, its Jacobian as a COO matrix (no duplicate entries)."""
        from scipy.sparse import coo_matrix

        U, T, p = self.split(z)
        F = np.zeros(self.Nu)
        nnz = assemble_phi(self.funcs.rhs, self.funcs.jac, bool(self.funcs.has_jac), self.mesh, U, T, p, self.ia,
                           self.ib, self.L, self.D, self.phw, F, self.rows, self.cols, self.vals, with_jac)
        if not with_jac:
            return F, None
        J = coo_matrix((self.vals[:nnz].copy(), (self.rows[:nnz].copy(), self.cols[:nnz].copy())),
                       shape=(self.Nu, self.Nu + 2))
        return F, J

    def column(self, J, k) -> np.ndarray:
        """Column k of the COO Jacobian as a dense vector."""
        out = np.zeros(self.Nu)
        sel = J.col == k
        out[J.row[sel]] = J.data[sel]
        return out

    def factor(self, J, c):
        """SuperLU of A = [Phi_(u,a); c^T] (the dense phase and border rows scaled down, see module
        docstring), assembled from the triplets in one conversion."""
        from scipy.sparse import csc_matrix
        from scipy.sparse.linalg import splu

        Nu = self.Nu
        self.row_scale = np.ones(Nu + 1)
        self.row_scale[Nu - 1] = 1e-6 / max(np.abs(self.phw).max(), 1e-300)  # the dense phase row
        self.row_scale[Nu] = 1e-6 / max(np.abs(c).max(), 1e-300)
        sel = J.col <= Nu
        r = np.concatenate([J.row[sel], np.full(Nu + 1, Nu)])
        k = np.concatenate([J.col[sel], np.arange(Nu + 1)])
        d = np.concatenate([J.data[sel] * self.row_scale[J.row[sel]], c * self.row_scale[Nu]])
        A = csc_matrix((d, (r, k)), shape=(Nu + 1, Nu + 1))
        self.factorizations += 1
        return splu(A, permc_spec="COLAMD")

    def solve(self, lu, rhs):
        return lu.solve(rhs * self.row_scale[:, None] if rhs.ndim == 2 else rhs * self.row_scale)

    def solve_t(self, lu, rhs):
        return lu.solve(rhs, trans="T") * self.row_scale


def _newton(sysm, z, c, tw, arc_target, s: LPCSettings):
    """Newton on (Phi, g, tw . z = arc_target) from z with border c. Returns (z, ok, iters, g, v)."""
    Nu = sysm.Nu
    e_last = np.zeros(Nu + 1)
    e_last[Nu] = 1.0
    e_a = np.zeros(Nu + 1)
    e_a[Nu] = 1.0  # position of a in (u, a) ordering is index Nu
    for it in range(1, s.max_newton_iter + 1):
        F, J = sysm.phi(z)
        if not np.all(np.isfinite(F)):
            return z, False, it, np.nan, None
        lu = sysm.factor(J, c)
        Jb = sysm.column(J, Nu + 1)
        R = np.zeros((Nu + 1, 3))
        R[:Nu, 0] = -F
        R[:Nu, 1] = -Jb
        R[Nu, 2] = 1.0
        X = sysm.solve(lu, R)
        X0, X1, v = X[:, 0], X[:, 1], X[:, 2]
        g = v[Nu]
        psi = sysm.solve_t(lu, e_a)[:Nu]
        # g_z = -d/d eps [Phi_z(z + eps vhat)^T psi] (central difference along (v, v_a, 0))
        vh = np.concatenate([v, [0.0]])
        eps = _fd_step(s.fd_rel, z, vh)
        _, Jp = sysm.phi(z + eps * vh)
        gz = -(Jp.T @ psi - J.T @ psi) / eps  # forward difference: g_z only steers Newton
        gua, gb = gz[: Nu + 1], gz[Nu + 1]
        twua, twb = tw[: Nu + 1], tw[Nu + 1]
        arc = tw @ z - arc_target
        M = np.array([[gua @ X1 + gb, gua @ v], [twua @ X1 + twb, twua @ v]])
        r = np.array([-g - gua @ X0, -arc - twua @ X0])
        try:
            db, sc = np.linalg.solve(M, r)
        except np.linalg.LinAlgError:
            return z, False, it, g, None
        dz = np.concatenate([X0 + db * X1 + sc * v, [db]])
        z = z + dz
        small = np.abs(dz).max() <= s.newton_tol * (1.0 + np.abs(z).max())
        if small and sysm.scaled(F, z) <= 1e3 * s.newton_tol:
            F2, J2 = sysm.phi(z)
            lu2 = sysm.factor(J2, c)
            R2 = np.zeros(Nu + 1)
            R2[Nu] = 1.0
            v2 = sysm.solve(lu2, R2)
            g2 = v2[Nu]
            if sysm.scaled(F2, z) <= s.newton_tol * 10 and abs(g2) <= s.newton_tol * 10:
                return z, True, it, g2, (v2, lu2, J2)
    return z, False, s.max_newton_iter, np.nan, None


def _fd_step(rel, z, d):
    """Step along d with eps |d_i| <= rel max(1, |z_i|) for every component (states of very
    different scales: an angle in rad beside a thrust in N)."""
    r = np.abs(d) / np.maximum(1.0, np.abs(z))
    return rel / max(float(r.max()), 1e-300)


@dataclass
class LPCSpecial:
    """A cusp of cycles on an LPC curve: ``index`` the curve point before it; ``cpc`` tau there."""

    name: str
    index: int
    pa: float
    pb: float
    T: float
    U: np.ndarray
    cpc: float
    located: bool


def _tangent(sysm, z, c, tw_prev, data, s, with_cpc=False, central=False):
    """Tangent of the LPC curve at a converged z (solves [Phi_z; g_z; tw_prev^T] t = e_last); with
    ``with_cpc`` also the CPC test tau = -g_(u,a) . v / |v|^2. g_z by a forward difference (error
    ~fd_rel: enough to steer and for the sign of tau) or with ``central`` a central one (relative step
    6e-6 ~ eps^(1/3): error ~1e-10, for locating the zero of tau)."""
    v, lu, J = data
    Nu = sysm.Nu
    Jb = sysm.column(J, Nu + 1)
    R = np.zeros((Nu + 1, 1))
    R[:Nu, 0] = -Jb
    X1 = sysm.solve(lu, R)[:, 0]
    e_a = np.zeros(Nu + 1)
    e_a[Nu] = 1.0
    psi = sysm.solve_t(lu, e_a)[:Nu]
    vh = np.concatenate([v, [0.0]])
    if central:
        eps = _fd_step(6e-6, z, vh)
        _, Jp = sysm.phi(z + eps * vh)
        _, Jm = sysm.phi(z - eps * vh)
        gz = -(Jp.T @ psi - Jm.T @ psi) / (2.0 * eps)
    else:
        eps = _fd_step(s.fd_rel, z, vh)
        _, Jp = sysm.phi(z + eps * vh)
        gz = -(Jp.T @ psi - J.T @ psi) / eps
    gua, gb = gz[: Nu + 1], gz[Nu + 1]
    M = np.array([[gua @ X1 + gb, gua @ v], [tw_prev[: Nu + 1] @ X1 + tw_prev[Nu + 1], tw_prev[: Nu + 1] @ v]])
    db, sc = np.linalg.solve(M, np.array([0.0, 1.0]))
    t = np.concatenate([db * X1 + sc * v, [db]])
    t = t / np.sqrt(t @ (sysm.W * t))
    if with_cpc:
        return t, float(-(gua @ v) / (v @ v))
    return t


def _locate_cpc(sysm, z0, t0, c, tau0, ds1, tau1, s):
    """Regula falsi (Illinois) for tau = 0 in the arclength sigma in (0, ds1) from z0 along t0 (tau
    at the trials by central differences). Returns (z, tau, located)."""
    tw = sysm.W * t0
    a, fa, b, fb = 0.0, tau0, ds1, tau1
    z, tau, side = None, np.nan, 0
    for _ in range(30):
        sig = b - fb * (b - a) / (fb - fa)
        zt, ok, _, _, data = _newton(sysm, z0 + sig * t0, c, tw, tw @ z0 + sig, s)
        if not ok:
            return z, tau, False
        _, ft = _tangent(sysm, zt, c, tw, data, s, with_cpc=True, central=True)
        z, tau = zt, ft
        if abs(ft) <= 1e-10 * max(abs(tau0), abs(tau1)) or abs(b - a) <= 1e-10 * ds1:
            return z, tau, True
        if ft * fb < 0:
            a, fa = b, fb
            b, fb = sig, ft
            side = 0
        else:
            b, fb = sig, ft
            if side == 1:
                fa *= 0.5  # Illinois: the retained end twice in a row
            side = 1
    return z, tau, False


def continue_lpc_curve(funcs, mesh, U, T, p, ia: int, ib: int, ncol: int, settings: LPCSettings | None = None, *,
                       direction: int = 1) -> LPCCurve:
    """LPC curve in (p[ia], p[ib]) from a guess (mesh, U, T, p) near an LPC point of the
    one-parameter family in p[ia] (e.g. the orbit of an LPC special point of
    :func:`krit_cli.numerics.orbits.families.continue_orbits`). ``direction`` = +1 starts with
    d p[ib] / ds > 0. The start is first corrected at fixed p[ib]."""
    s = settings or LPCSettings()
    U = np.ascontiguousarray(U, dtype=np.float64)
    n = U.shape[1]
    sysm = _System(funcs, mesh, ncol, n, p, ia, ib)
    if U.shape[0] != sysm.nnodes:
        raise ValueError(f"U has {U.shape[0]} nodes, the mesh and ncol need {sysm.nnodes}")
    z = np.concatenate([U.ravel(), [T, p[ia], p[ib]]])
    out = LPCCurve(int(ia), int(ib), sysm.mesh.copy(), int(ncol), [], "start_failed", "", p=sysm.p.copy())
    sysm.set_phase_reference(U)
    # border: the one-parameter tangent at the guess, from a generic (fixed pseudo-random) border,
    # for which A is regular wherever [Phi_u Phi_a] has full rank (also at the LPC itself)
    F, J = sysm.phi(z)
    c = np.random.default_rng(12345).standard_normal(sysm.Nu + 1)
    lu = sysm.factor(J, c)
    e = np.zeros((sysm.Nu + 1, 1))
    e[sysm.Nu, 0] = 1.0
    v = sysm.solve(lu, e)[:, 0]
    c = v / np.linalg.norm(v)
    tw = np.zeros(sysm.Nu + 2)
    tw[-1] = 1.0
    z, ok, it, g, data = _newton(sysm, z, c, tw, z[-1], s)
    if not ok:
        out.message = "Newton on the LPC start (at fixed second parameter) did not converge: is the guess near an LPC?"
        out.factorizations = sysm.factorizations
        return out
    out.points.append(_point(sysm, z, g, it))
    tw_dir = np.zeros(sysm.Nu + 2)
    tw_dir[-1] = 1.0
    t, tau = _tangent(sysm, z, c, tw_dir, data, s, with_cpc=True)
    out.points[-1].cpc = tau
    if np.sign(t[-1]) != np.sign(direction):
        t = -t
    ds = s.ds
    z_start = z.copy()
    while True:
        if len(out.points) >= s.max_points:
            out.end, out.message = "max_points", "point budget used up"
            break
        c = data[0] / np.linalg.norm(data[0])
        sysm.set_phase_reference(z[: sysm.nU].reshape(sysm.nnodes, n))
        tw = sysm.W * t
        zp = z + ds * t
        z1, ok, it, g, data1 = _newton(sysm, zp, c, tw, tw @ z + ds, s)
        if not ok:
            ds *= 0.5
            if ds < s.ds_min:
                out.end, out.message = "stopped_early", "corrector failed at the minimum step"
                break
            continue
        t1, tau1 = _tangent(sysm, z1, c, tw, data1, s, with_cpc=True)
        if t1 @ (sysm.W * t) < 0:
            t1 = -t1
        tau0 = out.points[-1].cpc
        if np.isfinite(tau0) and tau0 * tau1 < 0:
            zc, tc, ok_c = _locate_cpc(sysm, z, t, c, tau0, ds, tau1, s)
            if zc is not None:
                Uc, Tc, pc = sysm.split(zc)
                out.special.append(LPCSpecial("CPC", len(out.points) - 1, float(pc[ia]), float(pc[ib]), Tc,
                                              Uc.copy(), tc, ok_c))
        z, t, data = z1, t1, data1
        pt = _point(sysm, z, g, it)
        pt.cpc = tau1
        out.points.append(pt)
        if it <= 3:
            ds = min(ds * s.step_growth, s.ds_max)
        if not (s.pa_min <= pt.pa <= s.pa_max):
            out.end, out.message = "left_plane", "left the range of the first parameter"
            break
        if not (s.pb_min <= pt.pb <= s.pb_max):
            out.end, out.message = "left_plane", "left the range of the second parameter"
            break
        passed = _signed_overlap(out.points[-2], pt, sysm) < 0  # the profile went through zero amplitude
        if pt.amplitude < s.amplitude_min or passed:
            if passed:
                out.points.pop()  # the point beyond the GH point (the same cycles again, phase-shifted)
            out.end = "gh"
            out.gh = _extrapolate_gh(out.points)
            why = "passed through zero" if passed else f"fell below {s.amplitude_min:g}"
            out.message = (f"the cycle amplitude {why}: the LPC curve ends at a generalised Hopf point, "
                           f"extrapolated to ({out.gh[0]:.10g}, {out.gh[1]:.10g})")
            break
        if pt.T > s.period_max:
            out.end, out.message = "homoclinic", f"period {pt.T:.6g} exceeds period_max: approach to a homoclinic orbit"
            break
        if len(out.points) > 10 and np.sqrt((z - z_start) @ (sysm.W * (z - z_start))) < 0.5 * ds:
            out.end, out.message = "closed", "the curve closed on itself"
            break
    out.factorizations = sysm.factorizations
    return out


def correct_lpc_point(funcs, mesh, U, T, p, ia, ib, ncol, settings: LPCSettings | None = None) -> LPCPoint | None:
    """Newton on the LPC system at fixed p[ib] from a guess (for cross-checks); None if it fails."""
    s = settings or LPCSettings()
    c = continue_lpc_curve(funcs, mesh, U, T, p, ia, ib, ncol, LPCSettings(**{**vars(s), "max_points": 1}))
    return c.points[0] if c.points else None


def _point(sysm, z, g, it) -> LPCPoint:
    U, T, p = sysm.split(z)
    F, _ = sysm.phi(z, with_jac=False)
    return LPCPoint(U.copy(), T, float(p[sysm.ia]), float(p[sysm.ib]), float(g), sysm.scaled(F, z), int(it))


def _signed_overlap(q0: LPCPoint, q1: LPCPoint, sysm) -> float:
    """int_0^1 <x1 - mean x1, x0 - mean x0> dt: negative when the cycle passed through zero amplitude."""
    d0 = (q0.U - q0.U.mean(axis=0)).ravel()
    d1 = (q1.U - q1.U.mean(axis=0)).ravel()
    return float(d1 @ (sysm.W[: sysm.nU] * d0))


def _extrapolate_gh(points):
    """(a, b) at zero amplitude: quadratic in amplitude^2 through the last three points (exact
    for the Bautin normal form, where b = A^2 / 2 and a = -A^4 / 16)."""
    q = points[-3:]
    s2 = np.array([x.amplitude ** 2 for x in q])
    deg = min(2, len(q) - 1)
    a = np.polyfit(s2, [x.pa for x in q], deg)
    b = np.polyfit(s2, [x.pb for x in q], deg)
    return float(np.polyval(a, 0.0)), float(np.polyval(b, 0.0))
