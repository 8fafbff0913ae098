"""Two-dimensional cross-sections of domains of attraction (Goman & Khramtsovsky 1998, sec. 3,
figure 2; figures 10-13): a plane P2 through a point, a grid of initial conditions on it, and
every node integrated until it enters a guaranteed neighbourhood of a known attractor.

Neighbourhoods ("proximity" method in the terms of Datseris & Wagemakers, Chaos 32, 023104, 2022):

* stable equilibrium x_e: the sublevel set V(x) = (x - x_e)^T P (x - x_e) < c of the quadratic
  Lyapunov function of the linearisation, A^T P + P A = -Q (A = df/dx(x_e), Q = I;
  ``scipy.linalg.solve_continuous_lyapunov``). The level c is the largest value for which the
  *nonlinear* derivative dV/dt = 2 (x - x_e)^T P f(x) stays negative on the set, estimated by
  sampling: points x_e + r u on rays u (the state axes, their diagonals and random unit
  directions) at radii up to ``r_max``; c* = min V over the samples with dV/dt >= 0 (or the
  largest ellipsoid inside the sampled ball when there is none); c = safety * c* (default 0.5),
  then re-checked on shells of the chosen ellipsoid and halved until no sample violates.
  Sampling is an estimate, not a proof; the safety factor covers what falls between samples.
* stable closed orbit: its fixed point x* on the secant plane n.(x - x*) = 0, n = f(x*)/|f(x*)|
  (the Poincare section of the paper), found by Newton on the first-return map P in plane
  coordinates (Jacobian of P by central differences; its eigenvalues are the nontrivial Floquet
  multipliers). The neighbourhood on the plane is a sublevel set of the discrete Lyapunov
  function of the return map (DP^T W DP - W = -I), its level halved from an upper bound (a
  quarter of the orbit's size, half the distance to any other crossing of the orbit with the
  plane) until sampled points on shells (1/4 .. 5/4 of it) contract under the sampled return
  map in the W-norm with a transversal flow n.f(x) > 0 (see :func:`disc_radius`); the stop
  disc is the largest Euclidean disc inside it. A trajectory has entered the orbit's neighbourhood after
  ``hits`` consecutive crossings of the plane inside the disc (default 2).

Discovery (when the attractors are not listed): equilibria by Newton from seeds and from the
end states of long trajectories, kept when stable; closed orbits by recurrence (the recurrence
idea of Datseris & Wagemakers 2022, here on a Poincare section): a sample of grid nodes is
integrated for ``t_transient`` with the current neighbourhoods as stops; from the end state
x_a of a trajectory that entered none, the run continues for ``t_window`` recording crossings
of the plane through x_a with normal f(x_a). When the crossings return to x_a within a relative
tolerance at least twice with equal intervals the motion has settled on a cycle; the Poincare
Newton above refines it. A cycle is new only if no known cycle has the same period (relative
1e-3) and passes within 1e-2 of its size through the new fixed point; the remaining candidates
are re-run with the new neighbourhood as a stop, so one cycle is never counted twice.

Labels of the basin map: attractor index (equilibria first, then orbits), UNRESOLVED = -1
(t_max reached without entering any neighbourhood), DIVERGED = -2 (|x_i| > bound), FAILED = -3
(integration failure: step too small, step budget, non-finite right-hand side).
No file I/O.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit, types

from ..trajectories import integrate as _it
from ..core.newton import newton_equilibrium
from ..core.signatures import F64_1D, F64_2D, RHS_TYPE
from ..core.stability import classify

UNRESOLVED = -1
DIVERGED = -2
FAILED = -3
LABEL_NAMES = {UNRESOLVED: "unresolved", DIVERGED: "diverged", FAILED: "failed"}

DEFAULT_SAFETY = 0.5
DEFAULT_CONTRACTION = 0.9
DEFAULT_HITS = 2


# ------------------------------------------------------------------------------------------
# The section plane P2 and its grid
# ------------------------------------------------------------------------------------------
@dataclass
class SectionPlane:
    """Plane x = origin + u e1 + v e2 (e1, e2 orthonormal). For a plane of two state axes i, j
    (:meth:`axes`) the origin has x_i = x_j = 0, so (u, v) are the values of those states."""

    origin: np.ndarray
    e1: np.ndarray
    e2: np.ndarray

    @classmethod
    def axes(cls, center, i: int, j: int) -> "SectionPlane":
        """The plane of states i and j through ``center`` (the other states fixed there)."""
        c = np.array(center, dtype=np.float64, copy=True)
        if i == j:
            raise ValueError("the two axes of a section must differ")
        n = c.shape[0]
        e1 = np.zeros(n)
        e2 = np.zeros(n)
        e1[i] = 1.0
        e2[j] = 1.0
        c[i] = 0.0
        c[j] = 0.0
        return cls(c, e1, e2)

    @classmethod
    def from_directions(cls, center, d1, d2) -> "SectionPlane":
        """Plane through ``center`` spanned by d1, d2 (Gram-Schmidt; u = v = 0 at the centre)."""
        c = np.array(center, dtype=np.float64, copy=True)
        a = np.asarray(d1, dtype=np.float64)
        b = np.asarray(d2, dtype=np.float64)
        na = np.linalg.norm(a)
        if not na > 0:
            raise ValueError("section direction 1 is zero")
        e1 = a / na
        b = b - (b @ e1) * e1
        nb = np.linalg.norm(b)
        if not nb > 1e-12 * max(1.0, np.linalg.norm(d2)):
            raise ValueError("section directions are parallel")
        return cls(c, e1, b / nb)

    def point(self, u, v) -> np.ndarray:
        """States at plane coordinates (u, v) (broadcast: (..., n))."""
        u = np.asarray(u, dtype=np.float64)[..., None]
        v = np.asarray(v, dtype=np.float64)[..., None]
        return self.origin + u * self.e1 + v * self.e2

    def project(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Plane coordinates of the orthogonal projection of states x (..., n)."""
        d = np.asarray(x, dtype=np.float64) - self.origin
        return d @ self.e1, d @ self.e2

    def grid(self, u_range, v_range, n1: int, n2: int):
        """Nodes u (n1,), v (n2,) and states X0 (n1*n2, n), node k = j*n1 + i at (u_i, v_j)."""
        if n1 < 2 or n2 < 2:
            raise ValueError("a section grid needs at least 2 x 2 nodes")
        u = np.linspace(float(u_range[0]), float(u_range[1]), int(n1))
        v = np.linspace(float(v_range[0]), float(v_range[1]), int(n2))
        U, Vv = np.meshgrid(u, v)  # (n2, n1)
        X0 = np.ascontiguousarray(self.point(U.ravel(), Vv.ravel()))
        return u, v, X0


# ------------------------------------------------------------------------------------------
# Attractors and their neighbourhoods
# ------------------------------------------------------------------------------------------
@dataclass
class EquilibriumAttractor:
    """Stable equilibrium ``x`` with the Lyapunov ellipsoid (x - x_e)^T P (x - x_e) < level."""

    x: np.ndarray
    eigenvalues: np.ndarray
    P: np.ndarray
    level: float
    name: str = ""
    source: str = ""
    level_unsafe: float = np.nan  # c* before the safety factor
    samples: int = 0
    notes: list[str] = field(default_factory=list)
    kind: str = "equilibrium"

    @property
    def semi_axes(self) -> np.ndarray:
        """Semi-axis lengths of the ellipsoid, sqrt(level / eig(P)), largest first."""
        w = np.linalg.eigvalsh(self.P)
        return np.sort(np.sqrt(self.level / w))[::-1]

    @property
    def size(self) -> float:
        """Smallest semi-axis (radius of the largest ball inside the ellipsoid)."""
        return float(self.semi_axes[-1])

    def contains(self, X) -> np.ndarray:
        d = np.atleast_2d(X) - self.x
        return np.einsum("ki,ij,kj->k", d, self.P, d) < self.level


@dataclass
class OrbitAttractor:
    """Stable closed orbit: fixed point ``point`` on the secant plane with unit ``normal``,
    ``period``, nontrivial Floquet multipliers, disc ``radius`` and one period ``profile``."""

    point: np.ndarray
    normal: np.ndarray
    period: float
    multipliers: np.ndarray
    radius: float
    profile_t: np.ndarray
    profile: np.ndarray
    stable: bool
    name: str = ""
    source: str = ""
    residual: float = np.nan
    notes: list[str] = field(default_factory=list)
    kind: str = "orbit"
    DP: np.ndarray | None = None  # Jacobian of the first-return map in plane coordinates (basis)
    basis: np.ndarray | None = None  # (n, n-1) orthonormal basis of the secant plane

    @property
    def size(self) -> float:
        """Largest extent (max - min) of the orbit over the states."""
        return float(np.max(np.ptp(self.profile, axis=0)))

    def distance_to(self, x) -> float:
        """Euclidean distance from x to the orbit (profile polyline)."""
        return _polyline_distance(self.profile, np.asarray(x, dtype=np.float64))


def _polyline_distance(Y, x) -> float:
    a = Y[:-1]
    b = Y[1:]
    ab = b - a
    L2 = np.einsum("ki,ki->k", ab, ab)
    t = np.clip(np.einsum("ki,ki->k", x - a, ab) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    d = a + t[:, None] * ab - x
    return float(np.sqrt(np.min(np.einsum("ki,ki->k", d, d))))


# ---- Lyapunov ellipsoid -------------------------------------------------------------------
@njit(cache=True)
def _lyap_derivative(rhs, xe, p, P, u, r, x, f, d, Pd):
    """dV/dt = 2 d^T P f(x_e + d) at d = r u (NaN when f is not finite)."""
    n = xe.shape[0]
    for i in range(n):
        d[i] = r * u[i]
        x[i] = xe[i] + d[i]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += P[i, j] * d[j]
        Pd[i] = s
    rhs(x, p, f)
    dV = 0.0
    for i in range(n):
        dV += 2.0 * Pd[i] * f[i]
    return dV


@njit(types.float64(RHS_TYPE, F64_1D, F64_1D, F64_2D, F64_2D, F64_1D), cache=True)
def lyapunov_violation_level(rhs, xe, p, P, dirs, radii):
    """min V(d) = d^T P d over the samples d = r u (u a row of ``dirs``, r in increasing ``radii``)
    where the nonlinear derivative dV/dt = 2 d^T P f(x_e + d, p) >= 0 (or is not finite), the
    first violating radius of each ray refined by 30 bisections; +inf if none."""
    n = xe.shape[0]
    x = np.empty(n)
    f = np.empty(n)
    d = np.empty(n)
    Pd = np.empty(n)
    best = np.inf
    for k in range(dirs.shape[0]):
        for m in range(radii.shape[0]):
            r = radii[m]
            for i in range(n):
                d[i] = r * dirs[k, i]
                x[i] = xe[i] + d[i]
            V = 0.0
            for i in range(n):
                s = 0.0
                for j in range(n):
                    s += P[i, j] * d[j]
                Pd[i] = s
                V += d[i] * s
            if V >= best:
                break  # further out on this ray V only grows (P > 0)
            if not (_lyap_derivative(rhs, xe, p, P, dirs[k], r, x, f, d, Pd) < 0.0):
                # bisect between the last good radius and this one for the boundary
                lo = radii[m - 1] if m > 0 else 0.0
                hi = r
                for _ in range(30):
                    mid = 0.5 * (lo + hi)
                    if _lyap_derivative(rhs, xe, p, P, dirs[k], mid, x, f, d, Pd) < 0.0:
                        lo = mid
                    else:
                        hi = mid
                for i in range(n):
                    d[i] = hi * dirs[k, i]
                Vb = 0.0
                for i in range(n):
                    s = 0.0
                    for j in range(n):
                        s += P[i, j] * d[j]
                    Vb += d[i] * s
                if Vb < best:
                    best = Vb
                break
    return best


def _sample_directions(n: int, n_random: int, seed: int) -> np.ndarray:
    """Unit directions: +-axes, +-pairwise diagonals (n <= 20) and ``n_random`` random ones."""
    dirs = [np.eye(n), -np.eye(n)]
    if n <= 20:
        diag = []
        for i in range(n):
            for j in range(i + 1, n):
                for s in (1.0, -1.0):
                    d = np.zeros(n)
                    d[i] = 1.0
                    d[j] = s
                    diag.append(d / math.sqrt(2.0))
                    diag.append(-d / math.sqrt(2.0))
        if diag:
            dirs.append(np.array(diag))
    rng = np.random.default_rng(seed)
    g = rng.standard_normal((n_random, n))
    dirs.append(g / np.linalg.norm(g, axis=1)[:, None])
    return np.ascontiguousarray(np.vstack(dirs))


def lyapunov_ellipsoid(funcs, xe, p, *, r_max: float, Q=None, safety: float = DEFAULT_SAFETY,
                       n_random: int = 2000, n_radii: int = 60, seed: int = 0):
    """(P, level, level_unsafe, samples, notes) of the Lyapunov ellipsoid of the stable
    equilibrium x_e (see module docstring). ``r_max``: radius of the sampled ball [internal
    units]. Raises ValueError if df/dx(x_e) is not Hurwitz."""
    from scipy.linalg import solve_continuous_lyapunov

    xe = np.ascontiguousarray(xe, dtype=np.float64)
    p = np.ascontiguousarray(p, dtype=np.float64)
    n = xe.shape[0]
    A = _jacobian(funcs, xe, p)
    eig = np.linalg.eigvals(A)
    if not np.all(eig.real < 0):
        raise ValueError(f"equilibrium is not asymptotically stable (max Re(lambda) = {eig.real.max():.6g})")
    Qm = np.eye(n) if Q is None else np.asarray(Q, dtype=np.float64)
    P = solve_continuous_lyapunov(A.T, -Qm)  # A^T P + P A = -Q
    P = np.ascontiguousarray(0.5 * (P + P.T))
    wP = np.linalg.eigvalsh(P)
    if not wP.min() > 0:
        raise ValueError("Lyapunov matrix P is not positive definite (ill-conditioned linearisation)")
    dirs = _sample_directions(n, n_random, seed)
    radii = np.ascontiguousarray(r_max * np.geomspace(1e-4, 1.0, n_radii))
    c_star = lyapunov_violation_level(funcs.rhs, xe, p, P, dirs, radii)
    notes = []
    if not np.isfinite(c_star):
        c_star = float(r_max**2 * wP.min())  # the largest ellipsoid inside the sampled ball
        notes.append(f"dV/dt < 0 at every sample up to r_max = {r_max:.6g}: ellipsoid capped at that ball")
    c = safety * c_star
    # re-check shells of the chosen ellipsoid, P-normalised directions
    udirs = _sample_directions(n, n_random, seed + 1)
    scale = 1.0 / np.sqrt(np.einsum("ki,ij,kj->k", udirs, P, udirs))
    pdirs = np.ascontiguousarray(udirs * scale[:, None])  # V(r u) = r^2
    samples = dirs.shape[0] * n_radii
    for _ in range(30):
        shells = np.ascontiguousarray(math.sqrt(c) * np.linspace(0.05, 1.0, 20))
        v = lyapunov_violation_level(funcs.rhs, xe, p, P, pdirs, shells)
        samples += pdirs.shape[0] * shells.shape[0]
        if v >= c:
            break
        notes.append(f"shell check found dV/dt >= 0 at V = {v:.6g} < c = {c:.6g}: level lowered")
        c = safety * v
    return P, float(c), float(c_star), samples, notes


def _jacobian(funcs, x, p) -> np.ndarray:
    from ..core.derivatives import jacobian_entry

    n = x.shape[0]
    J = np.empty((n, n))
    jacobian_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), np.ascontiguousarray(x, dtype=np.float64),
                   np.ascontiguousarray(p, dtype=np.float64), J)
    return J


def equilibrium_attractor(funcs, x_guess, p, *, r_max: float, newton_tol: float = 1e-10, name: str = "",
                          source: str = "", safety: float = DEFAULT_SAFETY, n_random: int = 2000):
    """(EquilibriumAttractor | None, message): Newton from the guess, stable ones get their
    Lyapunov ellipsoid; None with the reason when Newton fails or the point is unstable."""
    nr = newton_equilibrium(funcs, np.ascontiguousarray(x_guess, dtype=np.float64), p, tol=newton_tol)
    if not nr.converged:
        return None, f"Newton did not converge (residual {nr.residual:.3g})"
    xe = nr.x
    A = _jacobian(funcs, xe, p)
    eig = np.linalg.eigvals(A)
    if not np.all(np.isfinite(eig)):
        return None, "Jacobian not finite at the equilibrium"
    if not np.all(eig.real < 0):
        kind = {1: "aperiodically", 2: "oscillatory", 3: "aperiodically and oscillatory"}.get(classify(eig), "")
        return None, f"equilibrium {kind} unstable (max Re(lambda) = {eig.real.max():.6g})".replace("  ", " ")
    P, c, c_star, samples, notes = lyapunov_ellipsoid(funcs, xe, p, r_max=r_max, safety=safety, n_random=n_random)
    return EquilibriumAttractor(xe.copy(), eig, P, c, name=name, source=source, level_unsafe=c_star, samples=samples,
                                notes=notes), ""


# ---- Poincare map and closed orbits -------------------------------------------------------
@dataclass
class IntegrationSettings:
    """Integrator options of every run of the basin computation."""

    method: str = "dopri5"
    rtol: float = 1e-8
    atol: float = 1e-10
    bound: float = 1e8
    max_steps: int = 1_000_000


def first_returns(funcs, X, p, point, normal, t_skip: float, t_max: float, ig: IntegrationSettings):
    """First crossing n.(x - point) = 0 from - to + after t_skip of every row of X (N, n).

    Returns (Xr (N, n), tr (N,), ok (N,) bool). Two ensemble runs: [0, t_skip] without events
    (so that a start on the plane is not counted), then a terminal plane event up to t_max."""
    X = np.ascontiguousarray(np.atleast_2d(X), dtype=np.float64)
    e1 = _it.integrate_ensemble(funcs, X, p, t_skip, method=ig.method, rtol=ig.rtol, atol=ig.atol, bound=ig.bound,
                                max_steps=ig.max_steps)
    ev = _it.PlaneEvent(normal=np.asarray(normal, dtype=float), point=np.asarray(point, dtype=float), direction=1,
                        terminal=1)
    e2 = _it.integrate_ensemble(funcs, e1.x, p, t_max, t0=t_skip, method=ig.method, rtol=ig.rtol, atol=ig.atol,
                                bound=ig.bound, max_steps=ig.max_steps, events=[ev])
    ok = (e1.status == _it.T_END) & (e2.status == _it.EVENT)
    return e2.x, e2.t, ok


def _plane_basis(normal) -> np.ndarray:
    """Orthonormal basis (n, n-1) of the plane orthogonal to ``normal``."""
    from scipy.linalg import null_space

    return null_space(np.asarray(normal, dtype=np.float64)[None, :])


def _unit_normal(funcs, x, p) -> np.ndarray:
    f = np.empty(x.shape[0])
    funcs.rhs(np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(p, dtype=np.float64), f)
    nf = np.linalg.norm(f)
    if not (np.isfinite(nf) and nf > 0):
        raise ValueError("f(x) = 0 or not finite: no secant plane through an equilibrium")
    return f / nf


def poincare_fixed_point(funcs, x0, T_guess, p, ig: IntegrationSettings, *, tol: float = 1e-8, max_iter: int = 20):
    """Newton on the first-return map of the plane through x0 with normal f(x0)/|f(x0)|.

    Returns (x*, normal, T, multipliers (n-1,), residual, converged, message). The Jacobian of
    the map in plane coordinates is by central differences (step 1e-5 of the orbit size
    estimate s = |f(x0)| T / (2 pi)); its eigenvalues are the nontrivial Floquet multipliers.
    Converged when |P(u) - u|_inf <= max(tol, 100 rtol) s."""
    p = np.ascontiguousarray(p, dtype=np.float64)
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    n = x0.shape[0]
    normal = _unit_normal(funcs, x0, p)
    E = _plane_basis(normal)
    t_skip = 0.1 * T_guess
    t_max = 3.0 * T_guess
    size = float(np.linalg.norm(_rhs(funcs, x0, p)) * T_guess / (2 * math.pi))
    h = 1e-5 * size
    res_tol = max(tol, 100.0 * ig.rtol) * size
    u = np.zeros(n - 1)
    res = np.inf
    mu = np.zeros(n - 1, dtype=complex)
    T = T_guess
    converged = False
    msg = ""
    for it in range(max_iter):
        base = x0 + E @ u
        pts = [base]
        for k in range(n - 1):
            pts.append(base + h * E[:, k])
            pts.append(base - h * E[:, k])
        Xr, tr, ok = first_returns(funcs, np.array(pts), p, x0, normal, t_skip, t_max, ig)
        if not np.all(ok):
            msg = "no return to the secant plane within 3 periods"
            break
        Pu = E.T @ (Xr - x0).T  # (n-1, 2n-1)
        g = Pu[:, 0] - u
        T = float(tr[0])
        DP = (Pu[:, 1::2] - Pu[:, 2::2]) / (2.0 * h)
        mu = np.linalg.eigvals(DP)
        res = float(np.max(np.abs(g)))
        if res <= res_tol:
            converged = True
            break
        try:
            du = np.linalg.solve(DP - np.eye(n - 1), -g)
        except np.linalg.LinAlgError:
            msg = "singular Poincare-map Jacobian (a multiplier equal to 1)"
            break
        nd = np.linalg.norm(du)
        if nd > 0.5 * size:
            du *= 0.5 * size / nd
        u = u + du
    if not converged and not msg:
        msg = f"Poincare Newton did not converge in {max_iter} iterations (residual {res:.3g})"
    xs = x0 + E @ u
    order = np.argsort(-np.abs(mu))
    return xs, normal, T, mu[order], res, converged, msg


def poincare_jacobian(funcs, xs, normal, T, p, ig: IntegrationSettings):
    """(DP, T_return, residual, E): central-difference Jacobian of the first-return map of the
    plane n.(x - xs) = 0 at xs in the plane basis E (n, n-1), the return time of xs and
    |P(xs) - xs|_inf; step 1e-5 of the orbit size estimate |f(xs)| T / (2 pi)."""
    n = xs.shape[0]
    E = _plane_basis(normal)
    h = 1e-5 * float(np.linalg.norm(_rhs(funcs, xs, p)) * T / (2 * math.pi))
    pts = [xs]
    for k in range(n - 1):
        pts.append(xs + h * E[:, k])
        pts.append(xs - h * E[:, k])
    Xr, tr, ok = first_returns(funcs, np.array(pts), p, xs, normal, 0.1 * T, 3.0 * T, ig)
    if not np.all(ok):
        return None, np.nan, np.inf, E
    Pu = E.T @ (Xr - xs).T
    DP = (Pu[:, 1::2] - Pu[:, 2::2]) / (2.0 * h)
    return DP, float(tr[0]), float(np.max(np.abs(Pu[:, 0]))), E


def fine_settings(ig: IntegrationSettings) -> IntegrationSettings:
    """Tighter tolerances for the attractor set-up runs (few trajectories, accuracy matters)."""
    return IntegrationSettings(ig.method, min(ig.rtol, 1e-10), min(ig.atol, 1e-12), ig.bound, ig.max_steps)


def orbit_attractor(funcs, x_guess, T_guess, p, ig: IntegrationSettings, *, name: str = "", source: str = "",
                    contraction: float = DEFAULT_CONTRACTION, n_shell_dirs: int = 24, n_profile: int = 400,
                    settle_periods: float = 0.0, seed: int = 0):
    """(OrbitAttractor | None, message): the closed orbit through/near x_guess with period
    about T_guess: optional settling integration, Poincare Newton, period, multipliers, the
    profile of one period and the disc radius (see module docstring)."""
    p = np.ascontiguousarray(p, dtype=np.float64)
    ig = fine_settings(ig)
    x = np.ascontiguousarray(x_guess, dtype=np.float64).copy()
    if settle_periods > 0:
        tr = _it.integrate(funcs, x, p, (0.0, settle_periods * T_guess), method=ig.method, rtol=ig.rtol, atol=ig.atol,
                           bound=ig.bound, max_steps=ig.max_steps, t_eval=[settle_periods * T_guess])
        if tr.status != _it.T_END:
            return None, f"settling run failed: {tr.message}"
        x = tr.x_final.copy()
    try:
        xs, _, T, mu, res, conv, msg = poincare_fixed_point(funcs, x, T_guess, p, ig)
    except ValueError as exc:
        return None, str(exc)
    if not conv:
        return None, msg
    # plane through the fixed point, normal along the flow there
    normal = _unit_normal(funcs, xs, p)
    DP, T_ret, res, E = poincare_jacobian(funcs, xs, normal, T, p, ig)
    if DP is None:
        return None, "fixed point does not return to its secant plane"
    T = T_ret
    mu = np.linalg.eigvals(DP)
    mu = mu[np.argsort(-np.abs(mu))]
    # independent check of a stable cycle: one run over 2.5 periods, every forward crossing recorded
    ev = _it.PlaneEvent(normal=normal, point=xs, direction=1)
    chk = _it.integrate(funcs, xs, p, (0.0, 2.5 * T), method=ig.method, rtol=ig.rtol, atol=ig.atol, bound=ig.bound,
                        max_steps=ig.max_steps, events=[ev], t_eval=[2.5 * T])
    keep = chk.t_events > 0.05 * T
    size_est = float(np.linalg.norm(_rhs(funcs, xs, p)) * T / (2 * math.pi))
    if np.all(np.abs(mu) < 1.0) and (chk.status != _it.T_END or keep.sum() < 2 or abs(chk.t_events[keep][0] - T) > 1e-6 * T
            or np.max(np.linalg.norm(chk.x_events[keep][:2] - xs, axis=1)) > 1e-5 * size_est):
        return None, "the Poincare fixed point failed the check by direct integration over two periods"
    tt = np.linspace(0.0, T, n_profile + 1)
    prof = _it.integrate(funcs, xs, p, (0.0, T), method=ig.method, rtol=ig.rtol, atol=ig.atol, bound=ig.bound,
                         max_steps=ig.max_steps, t_eval=tt)
    stable = bool(np.all(np.abs(mu) < 1.0))
    orb = OrbitAttractor(xs, normal, T, mu, 0.0, prof.t, prof.x, stable, name=name, source=source, residual=res,
                         DP=DP, basis=E)
    if not stable:
        return orb, f"closed orbit unstable (largest nontrivial multiplier |mu| = {np.abs(mu).max():.6g})"
    orb.radius, notes = disc_radius(funcs, orb, p, ig, contraction=contraction, n_dirs=n_shell_dirs, seed=seed)
    orb.notes.extend(notes)
    if not orb.radius > 0:
        return None, "no contracting disc found on the secant plane (multipliers close to 1?)"
    return orb, ""


def disc_radius(funcs, orb: OrbitAttractor, p, ig: IntegrationSettings, *, contraction: float = DEFAULT_CONTRACTION,
                n_dirs: int = 24, seed: int = 0, max_halvings: int = 24):
    """Radius of the Euclidean disc on the secant plane used as the orbit's stop region.

    Contraction is measured in the norm |u|_W = sqrt(u^T W u) of the discrete Lyapunov
    equation DP^T W DP - W = -I (plane coordinates u; DP the first-return Jacobian), in which
    the linearised return map contracts even when it is non-normal: |DP u|_W^2 =
    |u|_W^2 - |u|^2 <= q_lin^2 |u|_W^2, q_lin = sqrt(1 - 1/lambda_max(W)). The W-ellipsoid
    level rho is halved until sampled points on shells rho (1/4, 1/2, 3/4, 1, 5/4) (a 25 %
    margin) return with |P(x) - x*|_W <= q |x - x*|_W, q = max(contraction, (1 + q_lin)/2),
    and the flow crosses the plane forwards there (n.f(x) > 0). The disc is the largest
    Euclidean disc inside that ellipsoid, rho / sqrt(lambda_max(W)), and at most half the
    distance to any other crossing of the orbit with the plane."""
    from scipy.linalg import solve_discrete_lyapunov

    xs, nrm, T = orb.point, orb.normal, orb.period
    n = xs.shape[0]
    notes = []
    if n == 1 or orb.DP is None:
        return 0.0, ["no return-map Jacobian (one-dimensional system?)"]
    # other crossings of the orbit with the plane (same direction) bound the disc
    s = (orb.profile - xs) @ nrm
    idx = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    others = []
    for k in idx:
        th = s[k] / (s[k] - s[k + 1])
        y = orb.profile[k] + th * (orb.profile[k + 1] - orb.profile[k])
        if np.linalg.norm(y - xs) > 1e-6 * max(orb.size, 1e-12):
            others.append(np.linalg.norm(y - xs))
    r_euclid = 0.25 * orb.size
    if others:
        r_euclid = min(r_euclid, 0.5 * min(others))
        notes.append(f"orbit crosses its secant plane again at distance {min(others):.6g}")
    W = solve_discrete_lyapunov(orb.DP.T, np.eye(n - 1))
    W = 0.5 * (W + W.T)
    lam = np.linalg.eigvalsh(W)
    if not (np.all(np.isfinite(lam)) and lam.min() > 0):
        return 0.0, notes + ["discrete Lyapunov equation of the return map not solvable (multiplier on |mu| = 1?)"]
    q_lin = math.sqrt(max(0.0, 1.0 - 1.0 / lam.max()))
    q = max(contraction, 0.5 * (1.0 + q_lin))
    E = orb.basis
    rng = np.random.default_rng(seed)
    g = rng.standard_normal((n_dirs, n - 1))
    if n - 1 <= 3:
        g = np.vstack([np.eye(n - 1), -np.eye(n - 1), g])
    g /= np.sqrt(np.einsum("ki,ij,kj->k", g, W, g))[:, None]  # |g|_W = 1
    shells = np.array([0.25, 0.5, 0.75, 1.0, 1.25])  # 1.25: a margin beyond the disc
    rho = r_euclid * math.sqrt(lam.max())
    for _ in range(max_halvings):
        U = np.concatenate([r * rho * g for r in shells])  # plane coordinates
        pts = xs + U @ E.T
        dist0 = np.repeat(shells * rho, g.shape[0])
        f = np.array([_rhs(funcs, x, p) for x in pts])
        if np.all(f @ nrm > 0):
            Xr, tr, ok = first_returns(funcs, pts, p, xs, nrm, 0.1 * T, 3.0 * T, ig)
            Ur = (Xr - xs) @ E
            d1 = np.sqrt(np.einsum("ki,ij,kj->k", Ur, W, Ur))
            if np.all(ok & (d1 <= q * dist0)):
                notes.append(f"disc: W-norm contraction q = {q:.4g} (linear {q_lin:.4g}), "
                             f"cond(W) = {lam.max() / lam.min():.3g}")
                return float(rho / math.sqrt(lam.max())), notes
        rho *= 0.5
    return 0.0, notes + ["disc radius search failed"]


def _rhs(funcs, x, p):
    f = np.empty(x.shape[0])
    funcs.rhs(np.ascontiguousarray(x, dtype=np.float64), p, f)
    return f


# ------------------------------------------------------------------------------------------
# Stop set and basin map
# ------------------------------------------------------------------------------------------
def stop_set(attractors, hits: int = DEFAULT_HITS) -> _it.StopSet:
    """StopSet of the neighbourhoods; attractor order must be equilibria first, then orbits
    (the StopSet numbering: ellipsoids 0..K-1, then secant discs)."""
    eqs = [a for a in attractors if a.kind == "equilibrium"]
    orbs = [a for a in attractors if a.kind == "orbit"]
    if [a.kind for a in attractors] != ["equilibrium"] * len(eqs) + ["orbit"] * len(orbs):
        raise ValueError("attractors must list the equilibria first, then the orbits")
    ell = None
    if eqs:
        ell = _it.EllipsoidStop(np.array([a.x for a in eqs]), np.array([a.P for a in eqs]),
                                np.array([a.level for a in eqs]))
    sec = None
    if orbs:
        sec = _it.SecantStop(np.array([a.point for a in orbs]), np.array([a.normal for a in orbs]),
                             np.array([a.radius for a in orbs]), np.ones(len(orbs), dtype=np.int64), hits=int(hits))
    return _it.StopSet(ellipsoids=ell, secants=sec)


def labels_from_ensemble(ens) -> np.ndarray:
    """Basin labels from ensemble statuses: attractor index, UNRESOLVED, DIVERGED or FAILED."""
    lab = np.full(ens.status.shape[0], FAILED, dtype=np.int64)
    lab[ens.status == _it.ENTERED] = ens.attractor[ens.status == _it.ENTERED]
    lab[ens.status == _it.T_END] = UNRESOLVED
    lab[ens.status == _it.DIVERGED] = DIVERGED
    return lab


@dataclass
class BasinMap:
    """Labels (n2, n1) on the grid u (n1,), v (n2,), end times/statuses and statistics."""

    u: np.ndarray
    v: np.ndarray
    labels: np.ndarray
    t_end: np.ndarray
    status: np.ndarray
    x_end: np.ndarray
    n_steps: np.ndarray
    elapsed: float

    @property
    def n_nodes(self) -> int:
        return int(self.labels.size)

    def counts(self) -> dict[int, int]:
        vals, cnt = np.unique(self.labels, return_counts=True)
        return {int(a): int(b) for a, b in zip(vals, cnt)}

    def fraction(self, label: int) -> float:
        return float(np.mean(self.labels == label))

    def mean_time(self, label: int) -> float:
        sel = self.labels == label
        return float(np.mean(self.t_end[sel])) if np.any(sel) else float("nan")

    @property
    def nodes_per_second(self) -> float:
        return self.n_nodes / self.elapsed if self.elapsed > 0 else float("inf")


def basin_map(funcs, p, plane: SectionPlane, u_range, v_range, n1: int, n2: int, attractors, *, t_max: float,
              ig: IntegrationSettings | None = None, hits: int = DEFAULT_HITS, progress=None,
              block: int = 4096) -> BasinMap:
    """Integrate every node of the n1 x n2 grid until it enters a neighbourhood (see module doc).

    Nodes go to the parallel ensemble integrator in blocks of at most ``block`` nodes, sized so
    that a block takes about 0.25-0.5 s (``progress(stage, done, total)`` is called after each
    block, and a Ctrl-C is honoured between blocks). The nodes are independent, so the block
    sizes do not change the result."""
    ig = ig or IntegrationSettings()
    u, v, X0 = plane.grid(u_range, v_range, n1, n2)
    N = X0.shape[0]
    p = np.ascontiguousarray(p, dtype=np.float64)
    stops = stop_set(attractors, hits) if attractors else None
    t_end = np.empty(N)
    status = np.empty(N, dtype=np.int64)
    lab = np.empty(N, dtype=np.int64)
    x_end = np.empty_like(X0)
    steps = np.empty(N, dtype=np.int64)
    t0 = time.perf_counter()
    size, a = min(block, 64), 0
    while a < N:
        b = min(N, a + size)
        t_block = time.perf_counter()
        ens = _it.integrate_ensemble(funcs, X0[a:b], p, float(t_max), method=ig.method, rtol=ig.rtol, atol=ig.atol,
                                     bound=ig.bound, max_steps=ig.max_steps, stop=stops)
        t_end[a:b] = ens.t
        status[a:b] = ens.status
        lab[a:b] = labels_from_ensemble(ens)
        x_end[a:b] = ens.x
        steps[a:b] = ens.n_steps
        if progress:
            progress("integrating the grid", b, N)
        dt = time.perf_counter() - t_block
        size = min(block, 2 * size) if dt < 0.25 else (max(8, size // 2) if dt > 0.5 else size)
        a = b
    elapsed = time.perf_counter() - t0
    shape = (len(v), len(u))
    return BasinMap(u, v, lab.reshape(shape), t_end.reshape(shape), status.reshape(shape), x_end,
                    steps.reshape(shape), elapsed)


# ------------------------------------------------------------------------------------------
# Discovery
# ------------------------------------------------------------------------------------------
@dataclass
class DiscoverySettings:
    t_transient: float = 200.0
    t_window: float = 100.0
    recurrence_tol: float = 1e-3  # relative to the trajectory's extent
    max_candidates: int = 12  # unresolved end states examined
    max_rounds: int = 30
    period_rel_tol: float = 1e-3
    orbit_dist_rel_tol: float = 1e-2


@dataclass
class Discovery:
    attractors: list
    notes: list[str] = field(default_factory=list)
    duplicates: int = 0
    examined: int = 0
    unsettled: int = 0
    rounds: int = 0
    elapsed: float = 0.0


def sort_attractors(attractors) -> list:
    """Equilibria first, then orbits (the StopSet numbering)."""
    return [a for a in attractors if a.kind == "equilibrium"] + [a for a in attractors if a.kind == "orbit"]


def same_equilibrium(a: EquilibriumAttractor, x, rel=1e-6) -> bool:
    return bool(np.linalg.norm(a.x - x) <= rel * max(1.0, np.linalg.norm(x)))


def same_orbit(a: OrbitAttractor, b: OrbitAttractor, ds: DiscoverySettings) -> bool:
    """Same period (relative tol) and b's fixed point on a (within a fraction of a's size)."""
    if abs(a.period - b.period) > ds.period_rel_tol * a.period:
        return False
    return a.distance_to(b.point) <= ds.orbit_dist_rel_tol * max(a.size, 1e-12)


def recurrence_cycle(funcs, x_a, p, t_window: float, ig: IntegrationSettings, rel_tol: float = 1e-3):
    """Settled periodic motion from x_a: (T, message) with T the return time to the plane
    through x_a (normal f(x_a)) when at least two returns lie within rel_tol of the motion's
    extent from x_a with equal intervals; (nan, reason) otherwise. Also ('equilibrium') when
    the motion's extent is negligible."""
    x_a = np.ascontiguousarray(x_a, dtype=np.float64)
    try:
        normal = _unit_normal(funcs, x_a, p)
    except ValueError:
        return np.nan, "equilibrium"
    tt = np.linspace(0.0, t_window, 2001)
    ev = _it.PlaneEvent(normal=normal, point=x_a, direction=1, terminal=0)
    tr = _it.integrate(funcs, x_a, p, (0.0, t_window), method=ig.method, rtol=ig.rtol, atol=ig.atol, bound=ig.bound,
                       max_steps=ig.max_steps, t_eval=tt, events=[ev])
    if tr.status != _it.T_END:
        return np.nan, f"recurrence run stopped: {tr.message}"
    extent = float(np.max(np.ptp(tr.x, axis=0)))
    if extent <= 1e-9 * max(1.0, float(np.max(np.abs(x_a)))):
        return np.nan, "equilibrium"
    keep = tr.t_events > 1e-6 * t_window
    te, xe = tr.t_events[keep], tr.x_events[keep]
    d = np.linalg.norm(xe - x_a, axis=1)
    close = np.nonzero(d <= rel_tol * extent)[0]
    if close.size < 2:
        return np.nan, f"no settled recurrence within t = {t_window:g} ({close.size} close returns)"
    tc = np.concatenate([[0.0], te[close]])
    dt = np.diff(tc)
    T = dt[0]
    if np.max(np.abs(dt - T)) > 1e-2 * T:
        # returns at multiples of the period are fine, other spacings are not
        ratio = dt / T
        if np.max(np.abs(ratio - np.round(ratio))) > 1e-2:
            return np.nan, "irregular recurrence times (not periodic)"
    return float(T), ""


def discover_attractors(funcs, p, X_sample, *, known=(), equilibrium_seeds=(), r_max: float = 1.0,
                        ig: IntegrationSettings | None = None, ds: DiscoverySettings | None = None,
                        hits: int = DEFAULT_HITS, safety: float = DEFAULT_SAFETY,
                        contraction: float = DEFAULT_CONTRACTION, progress=None) -> Discovery:
    """Find stable equilibria and closed orbits reached from the sample X_sample (see module doc)."""
    t_start = time.perf_counter()
    ig = ig or IntegrationSettings()
    ds = ds or DiscoverySettings()
    p = np.ascontiguousarray(p, dtype=np.float64)
    atts = sort_attractors(list(known))
    out = Discovery(atts)

    def add_equilibrium(x, source):
        for a in atts:
            if a.kind == "equilibrium" and np.linalg.norm(a.x - x) <= 1e-3 * max(1.0, np.linalg.norm(x)):
                nr = newton_equilibrium(funcs, x, p)
                if nr.converged and same_equilibrium(a, nr.x):
                    return False
        att, msg = equilibrium_attractor(funcs, x, p, r_max=r_max, source=source, safety=safety)
        if att is None:
            return False
        if any(a.kind == "equilibrium" and same_equilibrium(a, att.x) for a in atts):
            out.duplicates += 1
            return False
        atts.append(att)
        atts[:] = sort_attractors(atts)
        return True

    for s in equilibrium_seeds:
        add_equilibrium(np.asarray(s, dtype=np.float64), "Newton from a seed")
    pending = np.ascontiguousarray(np.atleast_2d(X_sample), dtype=np.float64)
    slow = []  # end states still approaching a known equilibrium after t_transient
    for rnd in range(ds.max_rounds):
        out.rounds = rnd + 1
        if pending.shape[0] == 0 or out.examined >= ds.max_candidates:
            break
        if progress:
            progress("discovering attractors", rnd, ds.max_rounds)
        ens = _it.integrate_ensemble(funcs, pending, p, ds.t_transient, method=ig.method, rtol=ig.rtol,
                                     atol=ig.atol, bound=ig.bound, max_steps=ig.max_steps,
                                     stop=stop_set(atts, hits) if atts else None)
        rest = ens.x[ens.status == _it.T_END]
        if rest.shape[0] == 0:
            pending = rest
            break
        x_a = rest[0]
        pending = np.ascontiguousarray(rest[1:])
        out.examined += 1
        # a stable equilibrium Newton reaches from the end state is an attractor, new or known
        nr = newton_equilibrium(funcs, x_a, p)
        if nr.converged:
            if add_equilibrium(nr.x, "Newton from the end state of a trajectory"):
                pending = np.vstack([pending, x_a[None, :]])  # re-run: it should now enter the ellipsoid
                continue
            known_eq = [a for a in atts if a.kind == "equilibrium" and same_equilibrium(a, nr.x)]
            if known_eq and np.linalg.norm(nr.x - x_a) <= 0.5 * max(1.0, np.linalg.norm(x_a)):
                slow.append(known_eq[0].name or "a known equilibrium")
                out.notes.append(f"candidate {out.examined}: still approaching a known stable equilibrium at "
                                 f"t = {ds.t_transient:g} (slow convergence, not a new attractor)")
                continue
        T, msg = recurrence_cycle(funcs, x_a, p, ds.t_window, ig, ds.recurrence_tol)
        if not np.isfinite(T):
            if msg == "equilibrium":
                if add_equilibrium(x_a, "Newton from the end state of a trajectory"):
                    continue
            out.unsettled += 1
            out.notes.append(f"candidate {out.examined}: {msg}")
            continue
        orb, msg = orbit_attractor(funcs, x_a, T, p, ig, source="recurrence", contraction=contraction)
        if orb is None or not orb.stable:
            out.unsettled += 1
            out.notes.append(f"candidate {out.examined}: cycle with T = {T:.6g} rejected: {msg}")
            continue
        if any(a.kind == "orbit" and (same_orbit(a, orb, ds) or same_orbit(orb, a, ds)) for a in atts):
            out.duplicates += 1
            out.notes.append(f"candidate {out.examined}: cycle T = {orb.period:.6g} already known (not counted again)")
            continue
        atts.append(orb)
        atts[:] = sort_attractors(atts)
        pending = np.vstack([pending, x_a[None, :]])  # re-run it: it must now enter the new disc
    if pending.shape[0] and out.examined >= ds.max_candidates:
        out.notes.append(f"stopped after examining {out.examined} candidates (max_candidates); "
                         f"{pending.shape[0]} sample trajectories not classified")
    out.attractors = atts
    out.elapsed = time.perf_counter() - t_start
    return out
