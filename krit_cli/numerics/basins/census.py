"""Attractor census at one parameter point: which equilibria and closed orbits attract there.

Used to paint the regions of a two-parameter plane by their attractor sets (the ``regions``
block of a boundary study). At a parameter point p:

1. the equilibrium is corrected by Newton from a guess (the neighbouring point's) and is an
   attractor when every eigenvalue has Re < -``stability_tol``;
2. every closed orbit of a neighbouring point (``tracked``) is corrected by Newton on its
   first-return map (:func:`~.neighbourhoods.poincare_fixed_point`); it is present when the
   Newton converges and every nontrivial multiplier has |mu| < 1 (a tracked orbit keeps its
   family number, so the orbits of one family are one class over the plane; two numbers that
   meet on one orbit are reported in ``Census.merged``);
3. every start of ``starts`` is integrated for ``t_transient``; its end state is counted for
   the stable equilibrium when it lies within ``eq_radius`` of it (scaled norm, below), for a
   known orbit when it lies within ``orbit_radius`` x the orbit's size of its profile, and
   otherwise gives a new orbit when the Poincare Newton from it (period from its plane
   returns) converges to a stable closed orbit. A start that does none of these is
   *unsettled*: counted, never guessed.

The census is a sampling statement: an attractor whose domain misses every start and that no
neighbour hands on is not seen. Distances use the scaled norm |x|_w = |x / max(1, |x_e|)|
(x_e the equilibrium), so states of very different size (thrust in N, angles in rad) weigh
alike. No file I/O.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.newton import newton_equilibrium
from ..trajectories import integrate as _it
from .discovery import return_times
from .neighbourhoods import _jacobian, _unit_normal, fine_settings, poincare_fixed_point, poincare_jacobian
from .sections import IntegrationSettings


@dataclass(eq=False)
class CensusOrbit:
    """A stable closed orbit at one parameter point: a point on it, its period [time], its
    nontrivial Floquet multipliers, one period of states ``profile`` (k, n) and its family
    number (equal for orbits tracked from one another)."""

    point: np.ndarray
    period: float
    multipliers: np.ndarray
    profile: np.ndarray
    family: int
    source: str

    @property
    def amplitude(self) -> np.ndarray:
        """Peak-to-peak extent of every state over one period (internal units)."""
        return np.ptp(self.profile, axis=0)

    @property
    def max_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers))) if self.multipliers.size else float("nan")


@dataclass
class Census:
    """What attracts at one parameter point (see module docstring)."""

    x_eq: np.ndarray | None
    eigenvalues: np.ndarray
    eq_stable: bool
    orbits: list[CensusOrbit] = field(default_factory=list)
    starts_to_eq: int = 0
    starts_to_orbit: list[int] = field(default_factory=list)
    unsettled: int = 0
    notes: list[str] = field(default_factory=list)
    merged: list[tuple[int, int]] = field(default_factory=list)  # family numbers found to be one family


@dataclass
class CensusSettings:
    t_transient: float = 300.0  # integration of each start before its end state is classified [time]
    t_window: float = 40.0  # plane-return window for the period of a new orbit [time]
    eq_radius: float = 2e-3  # end state within this scaled distance of the stable equilibrium [-]
    orbit_radius: float = 0.02  # end state within this fraction of an orbit's size of its profile [-]
    stability_tol: float = 1e-7  # equilibrium stable when max Re lambda < -stability_tol [1/time]
    n_profile: int = 200  # samples of one period kept per orbit [count]
    extend_factor: float = 2.0  # a start near the stable equilibrium is integrated this x t_transient more [-]


def _scale(x_eq, n):
    return np.maximum(1.0, np.abs(x_eq)) if x_eq is not None else np.ones(n)


def _profile(funcs, x, T, p, ig: IntegrationSettings, n: int) -> np.ndarray | None:
    tt = np.linspace(0.0, T, n + 1)
    tr = _it.integrate(funcs, x, p, (0.0, T), method=ig.method, rtol=ig.rtol, atol=ig.atol, bound=ig.bound,
                       max_steps=ig.max_steps, t_eval=tt)
    return tr.x if tr.status == _it.T_END else None


def _distance_to_profile(Y, x, w) -> float:
    """Scaled distance from x to the closed polyline Y (rows), |.|_w."""
    a, b = Y[:-1] / w, Y[1:] / w
    xs = x / w
    ab = b - a
    L2 = np.einsum("ki,ki->k", ab, ab)
    t = np.clip(np.einsum("ki,ki->k", xs - a, ab) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    d = a + t[:, None] * ab - xs
    return float(np.sqrt(np.min(np.einsum("ki,ki->k", d, d))))


def _orbit_size(Y, w) -> float:
    return float(np.linalg.norm(np.ptp(Y / w, axis=0)))


def _settles_to(funcs, xa, x_eq, w, p, ig, cs: CensusSettings) -> bool:
    """End state xa within eq_radius of the stable equilibrium x_eq; or, within 10 eq_radius,
    after ``extend_factor`` x t_transient more (a slowly attracting equilibrium)."""
    d = float(np.linalg.norm((xa - x_eq) / w))
    if d <= cs.eq_radius:
        return True
    if d > 10.0 * cs.eq_radius or cs.extend_factor <= 0:
        return False
    tr = _it.integrate(funcs, xa, p, (0.0, cs.extend_factor * cs.t_transient), method=ig.method, rtol=ig.rtol,
                       atol=ig.atol, bound=ig.bound, max_steps=ig.max_steps,
                       t_eval=[cs.extend_factor * cs.t_transient])
    return tr.status == _it.T_END and float(np.linalg.norm((tr.x_final - x_eq) / w)) <= cs.eq_radius


def _stable_orbit(funcs, x, T, p, ig, cs: CensusSettings, family: int, source: str):
    """(CensusOrbit | None, message): Poincare Newton from (x, T), kept when stable."""
    ig = fine_settings(ig)
    try:
        xs, _, T1, mu, _res, conv, msg = poincare_fixed_point(funcs, x, T, p, ig)
    except ValueError as exc:
        return None, str(exc)
    if not conv:
        return None, f"Poincare Newton did not converge: {msg}"
    # multipliers of the return map at the converged fixed point (not at the last iterate)
    DP, T_ret, _res, _E = poincare_jacobian(funcs, xs, _unit_normal(funcs, xs, p), T1, p, ig)
    if DP is None:
        return None, "the fixed point does not return to its secant plane"
    T1 = T_ret
    mu = np.linalg.eigvals(DP)
    if not np.all(np.abs(mu) < 1.0):
        return None, f"closed orbit unstable (|mu| max {np.max(np.abs(mu)):.6g})"
    Y = _profile(funcs, xs, T1, p, ig, cs.n_profile)
    if Y is None:
        return None, "the profile run of one period failed"
    return CensusOrbit(xs, float(T1), mu, Y, family, source), ""


def _same_orbit(a: CensusOrbit, b: CensusOrbit, w, cs: CensusSettings) -> bool:
    if abs(a.period - b.period) > 1e-3 * a.period:
        return False
    return _distance_to_profile(a.profile, b.point, w) <= cs.orbit_radius * _orbit_size(a.profile, w)


def attractor_census(funcs, p, x_eq_guess, starts, *, tracked=(), ig: IntegrationSettings | None = None,
                     cs: CensusSettings | None = None, next_family: int = 0, newton_tol: float = 1e-10):
    """The attractors at parameter vector p (module docstring). ``tracked``: CensusOrbit
    objects of neighbouring points; ``next_family``: the number given to the first new family.
    Returns (Census, next_family)."""
    ig = ig or IntegrationSettings()
    cs = cs or CensusSettings()
    p = np.ascontiguousarray(p, dtype=np.float64)
    X0 = np.ascontiguousarray(np.atleast_2d(starts), dtype=np.float64)
    n = X0.shape[1]
    nr = newton_equilibrium(funcs, np.ascontiguousarray(x_eq_guess, dtype=np.float64), p, tol=newton_tol)
    if nr.converged:
        x_eq = nr.x.copy()
        lam = np.linalg.eigvals(_jacobian(funcs, x_eq, p))
        stable = bool(np.max(lam.real) < -cs.stability_tol)
    else:
        x_eq, lam, stable = None, np.empty(0, dtype=complex), False
    census = Census(x_eq, lam, stable)
    if x_eq is None:
        census.notes.append(f"equilibrium: Newton did not converge (residual {nr.residual:.3g})")
    w = _scale(x_eq, n)

    def add(orb):
        for other in census.orbits:
            if _same_orbit(other, orb, w, cs) or _same_orbit(orb, other, w, cs):
                if other.family != orb.family:  # two numbers met on one orbit: one family
                    census.merged.append((other.family, orb.family))
                return other
        census.orbits.append(orb)
        census.starts_to_orbit.append(0)
        return orb

    for t in tracked:
        orb, _msg = _stable_orbit(funcs, t.point, t.period, p, ig, cs, t.family, "tracked from a neighbouring point")
        if orb is not None:
            add(orb)
    ens = _it.integrate_ensemble(funcs, X0, p, cs.t_transient, method=ig.method, rtol=ig.rtol, atol=ig.atol,
                                 bound=ig.bound, max_steps=ig.max_steps)
    for k in range(X0.shape[0]):
        if ens.status[k] != _it.T_END:
            census.unsettled += 1
            census.notes.append(f"start {k + 1}: integration stopped ({_it.STATUS_NAMES.get(int(ens.status[k]), '?')})")
            continue
        xa = ens.x[k]
        if stable and _settles_to(funcs, xa, x_eq, w, p, ig, cs):
            census.starts_to_eq += 1
            continue
        hit = [i for i, o in enumerate(census.orbits)
               if _distance_to_profile(o.profile, xa, w) <= cs.orbit_radius * _orbit_size(o.profile, w)]
        if hit:
            census.starts_to_orbit[hit[0]] += 1
            continue
        te, _, _ = return_times(funcs, xa, p, cs.t_window, ig)
        if te.size < 2:
            census.unsettled += 1
            census.notes.append(f"start {k + 1}: no periodic return within t = {cs.t_window:g} after "
                                f"t = {cs.t_transient:g}")
            continue
        orb, msg = _stable_orbit(funcs, xa, float(np.median(np.diff(np.concatenate([[0.0], te])))), p, ig, cs,
                                 next_family, f"start {k + 1}")
        if orb is None:
            census.unsettled += 1
            census.notes.append(f"start {k + 1}: {msg}")
            continue
        kept = add(orb)
        if kept is orb:
            next_family += 1
        census.starts_to_orbit[next(i for i, o in enumerate(census.orbits) if o is kept)] += 1
    return census, next_family

