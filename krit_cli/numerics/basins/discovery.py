"""Discovery (when the attractors are not listed): equilibria by Newton from seeds and from the
end states of long trajectories, kept when stable; closed orbits by recurrence (the recurrence
idea of Datseris & Wagemakers 2022, here on a Poincare section): a sample of grid nodes is
integrated for ``t_transient`` with the current neighbourhoods as stops; from the end state
x_a of a trajectory that entered none, the run continues for ``t_window`` recording crossings
of the plane through x_a with normal f(x_a). When the crossings return to x_a within a relative
tolerance at least twice with equal intervals the motion has settled on a cycle; the Poincare
Newton above refines it. A cycle is new only if no known cycle has the same period (relative
1e-3) and passes within 1e-2 of its size through the new fixed point; the remaining candidates
are re-run with the new neighbourhood as a stop, so one cycle is never counted twice.
No file I/O.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..trajectories import integrate as _it
from ..core.newton import newton_equilibrium
from .maps import stop_set
from .neighbourhoods import (EquilibriumAttractor, OrbitAttractor, _unit_normal, equilibrium_attractor,
                             orbit_attractor)
from .sections import DEFAULT_CONTRACTION, DEFAULT_HITS, DEFAULT_SAFETY, IntegrationSettings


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

