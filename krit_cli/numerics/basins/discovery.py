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

A candidate whose returns do not settle within ``t_window`` (a slowly attracting cycle, a torus,
a chaotic set) is tried by the Poincare Newton from its first return time; when that finds no
stable cycle, the largest Lyapunov exponent of the motion (Benettin et al., Meccanica 15, 9,
1980: two trajectories d0 apart, renormalised every ``t_renorm``) separates a chaotic set
(lambda_1 T_r > ``chaos_threshold``, T_r the mean return time) from quasi-periodic motion on
a torus; either is reported as an :class:`AperiodicAttractor`, never as a cycle. Such sets have
no guaranteed neighbourhood here: the nodes that reach them stay UNRESOLVED.

:func:`resolve_unresolved` finds attractors from the nodes of a map themselves: the end states
of the UNRESOLVED nodes are the candidates, and every node still unresolved is integrated again
from its initial state with the new neighbourhoods as stops (no label is inferred).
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
    t_lyapunov: float = 200.0  # length of the largest-Lyapunov-exponent run [s]
    chaos_threshold: float = 0.05  # lambda_1 x mean return time above which the set is chaotic [-]
    set_dist_rel_tol: float = 0.05  # same set: the motion's box agrees to this fraction of the set's extent


@dataclass
class AperiodicAttractor:
    """Attracting set that is neither an equilibrium nor a closed orbit (``kind`` 'aperiodic'):
    ``type`` 'chaotic' or 'quasi-periodic', largest Lyapunov exponent ``lyapunov`` [1/s], mean
    return time to its secant plane ``return_time`` [s], a trajectory sample ``profile`` on it."""

    x: np.ndarray
    type: str
    lyapunov: float
    return_time: float
    profile_t: np.ndarray
    profile: np.ndarray
    name: str = ""
    source: str = "recurrence failed, largest Lyapunov exponent"
    notes: list[str] = field(default_factory=list)
    kind: str = "aperiodic"

    @property
    def size(self) -> float:
        return float(np.max(np.ptp(self.profile, axis=0)))

    def same_set(self, samples, rel_tol: float) -> bool:
        """True when a trajectory sample (k, n) of another candidate fills the same box: every
        coordinate's min and max agree within rel_tol of this set's extent (a set is compared
        by where its motion goes, not by one point: a point on a torus or a chaotic set can be
        far from any sample of a finite run on it)."""
        S = np.asarray(samples, dtype=np.float64)
        tol = rel_tol * max(self.size, 1e-12)
        return bool(np.all(np.abs(S.min(axis=0) - self.profile.min(axis=0)) <= tol)
                    and np.all(np.abs(S.max(axis=0) - self.profile.max(axis=0)) <= tol))


@dataclass
class Discovery:
    attractors: list
    notes: list[str] = field(default_factory=list)
    duplicates: int = 0
    examined: int = 0
    unsettled: int = 0
    rounds: int = 0
    elapsed: float = 0.0
    aperiodic: list = field(default_factory=list)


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
                        contraction: float = DEFAULT_CONTRACTION, known_sets=(), progress=None) -> Discovery:
    """Find stable equilibria and closed orbits reached from the sample X_sample (see module doc)."""
    t_start = time.perf_counter()
    ig = ig or IntegrationSettings()
    ds = ds or DiscoverySettings()
    p = np.ascontiguousarray(p, dtype=np.float64)
    atts = sort_attractors(list(known))
    out = Discovery(atts)
    sets = list(known_sets)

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
        known_eq = [a for a in atts if a.kind == "equilibrium" and nr.converged and same_equilibrium(a, nr.x)]
        T, msg = recurrence_cycle(funcs, x_a, p, ds.t_window, ig, ds.recurrence_tol)
        if not np.isfinite(T):
            if msg == "equilibrium":
                if add_equilibrium(x_a, "Newton from the end state of a trajectory"):
                    continue
            if sets and msg != "equilibrium":
                try:
                    samples = return_times(funcs, x_a, p, ds.t_window, ig)[2]
                except ValueError:
                    samples = None
                if samples is not None and any(a.same_set(samples, ds.set_dist_rel_tol) for a in sets):
                    out.duplicates += 1
                    out.notes.append(f"candidate {out.examined}: on a known aperiodic set (not counted again)")
                    continue
            found, msg2 = classify_unsettled(funcs, x_a, p, ig, ds, contraction,
                                             approaching=known_eq[0] if known_eq else None)
            if found is None and msg2.startswith("still approaching"):
                slow.append(known_eq[0].name or "a known equilibrium")
                out.notes.append(f"candidate {out.examined}: {msg2} at t = {ds.t_transient:g} (slow convergence, "
                                 "not a new attractor)")
                continue
            if found is None or found.kind == "aperiodic":
                out.unsettled += 1
                out.notes.append(f"candidate {out.examined}: {msg}" + (f"; {msg2}" if msg2 else ""))
                if found is not None:
                    sets.append(found)
                    out.aperiodic.append(found)
                    out.notes.append(f"candidate {out.examined}: {found.type} attractor (no cycle): {found.notes[-1]}")
                continue
            orb, msg = found, ""
        else:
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



def largest_lyapunov(funcs, x0, p, t_total: float, ig: IntegrationSettings, *, t_renorm: float = 0.5,
                     d0_rel: float = 1e-8):
    """Largest Lyapunov exponent lambda_1 = (1 / t) sum_k ln(|d_k| / d0) [1/s] of the motion from
    x0 (Benettin et al. 1980): a companion trajectory d0 = d0_rel max(1, |x0|) away is carried
    along and pulled back to distance d0 every ``t_renorm`` s, over ``t_total`` s. Returns
    (lambda_1, t_done): t_done < t_total when a run stopped early (divergence, failure)."""
    x = np.ascontiguousarray(x0, dtype=np.float64).copy()
    n = x.shape[0]
    d0 = d0_rel * max(1.0, float(np.linalg.norm(x)))
    rng = np.random.default_rng(12345)
    e = rng.standard_normal(n)
    y = x + d0 * e / np.linalg.norm(e)
    acc = 0.0
    t = 0.0
    n_seg = max(1, int(round(t_total / t_renorm)))
    for _ in range(n_seg):
        ens = _it.integrate_ensemble(funcs, np.vstack([x, y]), p, t + t_renorm, t0=t, method=ig.method,
                                     rtol=min(ig.rtol, 1e-10), atol=min(ig.atol, 1e-12), bound=ig.bound,
                                     max_steps=ig.max_steps)
        if not np.all(ens.status == _it.T_END):
            break
        x, y = ens.x[0].copy(), ens.x[1]
        d = float(np.linalg.norm(y - x))
        if not d > 0:
            break
        acc += np.log(d / d0)
        y = x + (d0 / d) * (y - x)
        t += t_renorm
    return (acc / t if t > 0 else float("nan")), t


def return_times(funcs, x_a, p, t_window: float, ig: IntegrationSettings):
    """(times (m,), crossing states (m, n), samples (k, n)) of the forward crossings of the plane
    through x_a with normal f(x_a) over ``t_window`` (empty when the run stops early)."""
    x_a = np.ascontiguousarray(x_a, dtype=np.float64)
    normal = _unit_normal(funcs, x_a, p)
    ev = _it.PlaneEvent(normal=normal, point=x_a, direction=1, terminal=0)
    tt = np.linspace(0.0, t_window, 2001)
    tr = _it.integrate(funcs, x_a, p, (0.0, t_window), method=ig.method, rtol=ig.rtol, atol=ig.atol, bound=ig.bound,
                       max_steps=ig.max_steps, t_eval=tt, events=[ev])
    if tr.status != _it.T_END:
        return np.empty(0), np.empty((0, x_a.shape[0])), tr.x
    keep = tr.t_events > 1e-6 * t_window
    return tr.t_events[keep], tr.x_events[keep], tr.x


def classify_unsettled(funcs, x_a, p, ig: IntegrationSettings, ds: DiscoverySettings, contraction: float,
                       approaching: EquilibriumAttractor | None = None):
    """A candidate whose returns did not settle: (OrbitAttractor | AperiodicAttractor | None, message).

    First the Poincare Newton from x_a with the first return time as the period guess (a slowly
    attracting cycle converges there); then, when Newton from x_a reached the stable equilibrium
    ``approaching``, the motion is still approaching it if its Lyapunov function V = d^T P d
    falls over the window (mean of the last third < 0.9 x mean of the first third); otherwise
    the largest Lyapunov exponent decides between 'chaotic' (lambda_1 T_r > chaos_threshold)
    and 'quasi-periodic' (a torus)."""
    try:
        te, xe, samples = return_times(funcs, x_a, p, ds.t_window, ig)
    except ValueError:
        return None, "equilibrium"
    if te.size < 3:
        return None, f"fewer than 3 returns to the secant plane in t = {ds.t_window:g}"
    T1 = float(te[0])
    orb, msg = orbit_attractor(funcs, x_a, T1, p, ig, source="Poincare Newton from an unsettled end state",
                               contraction=contraction)
    if orb is not None and orb.stable:
        return orb, ""
    if approaching is not None:
        d = samples - approaching.x
        Vs = np.einsum("ki,ij,kj->k", d, approaching.P, d)
        m = Vs.shape[0] // 3
        if m >= 1 and np.mean(Vs[-m:]) < 0.9 * np.mean(Vs[:m]):
            return None, f"still approaching the stable equilibrium {approaching.name}".rstrip()
    lam, t_done = largest_lyapunov(funcs, x_a, p, ds.t_lyapunov, ig)
    if not t_done >= 0.99 * ds.t_lyapunov:
        return None, f"Lyapunov-exponent run stopped at t = {t_done:g}"
    Tr = float(np.mean(np.diff(np.concatenate([[0.0], te]))))
    kind = "chaotic" if lam * Tr > ds.chaos_threshold else "quasi-periodic"
    k = max(2, samples.shape[0])
    att = AperiodicAttractor(np.asarray(x_a, dtype=np.float64).copy(), kind, float(lam), Tr,
                             np.linspace(0.0, ds.t_window, k), samples)
    att.notes.append(f"largest Lyapunov exponent {lam:.4g} 1/s over {ds.t_lyapunov:g} s, mean return time "
                     f"{Tr:.4g} s (lambda_1 T_r = {lam * Tr:.3g}; chaotic above {ds.chaos_threshold:g}); "
                     f"Poincare Newton: {msg or 'unstable cycle'}")
    return att, ""


def resolve_unresolved(funcs, p, X0, labels, t_end, attractors, *, t_max: float, ig: IntegrationSettings,
                       ds: DiscoverySettings, hits: int = DEFAULT_HITS, r_max: float = 1.0,
                       safety: float = DEFAULT_SAFETY, contraction: float = DEFAULT_CONTRACTION,
                       x_end=None, status=None, n_steps=None, known_sets=(), max_rounds: int = 3, progress=None):
    """Discovery from the nodes themselves: the end states of the UNRESOLVED nodes (label -1) are
    candidates (:func:`discover_attractors`); when new attractors appear, the nodes still
    unresolved are integrated again from X0 up to t_max with all neighbourhoods as stops.

    Returns (attractors, labels, t_end, x_end, Discovery, nodes re-integrated); ``status`` and
    ``n_steps`` (flat views) are updated in place. Labels of resolved nodes are renumbered to
    the new attractor order (equilibria first)."""
    from .sections import UNRESOLVED
    from .maps import labels_from_ensemble

    labels = np.array(labels, dtype=np.int64).ravel().copy()
    t_end = np.array(t_end, dtype=np.float64).ravel().copy()
    x_end = np.array(x_end, dtype=np.float64).copy()
    atts = list(attractors)
    total = Discovery(atts, aperiodic=list(known_sets))
    rerun = 0
    for _ in range(max_rounds):
        idx = np.nonzero(labels == UNRESOLVED)[0]
        if idx.size == 0:
            break
        # candidates spread over the unresolved end states: farthest-point order
        cand = _spread(x_end[idx], ds.max_candidates)
        d = discover_attractors(funcs, p, x_end[idx][cand], known=atts, r_max=r_max, ig=ig, ds=ds, hits=hits,
                                safety=safety, contraction=contraction, known_sets=total.aperiodic, progress=progress)
        total.notes += d.notes
        total.duplicates += d.duplicates
        total.examined += d.examined
        total.unsettled += d.unsettled
        total.rounds += d.rounds
        new_sets = [s for s in d.aperiodic if not any(s is t for t in total.aperiodic)]
        total.aperiodic += new_sets
        if len(d.attractors) == len(atts):
            break
        old = atts
        atts = d.attractors
        remap = np.array([next(j for j, b in enumerate(atts) if b is a) for a in old], dtype=np.int64)
        sel = labels >= 0
        labels[sel] = remap[labels[sel]]
        if progress:
            progress("re-integrating unresolved nodes", 0, idx.size)
        ens = _it.integrate_ensemble(funcs, X0[idx], p, float(t_max), method=ig.method, rtol=ig.rtol, atol=ig.atol,
                                     bound=ig.bound, max_steps=ig.max_steps, stop=stop_set(atts, hits))
        rerun += idx.size
        labels[idx] = labels_from_ensemble(ens)
        t_end[idx] = ens.t
        x_end[idx] = ens.x
        if status is not None:
            status[idx] = ens.status
        if n_steps is not None:
            n_steps[idx] = ens.n_steps
    total.attractors = atts
    return atts, labels, t_end, x_end, total, rerun


def _spread(X, k: int) -> np.ndarray:
    """Indices of up to k rows of X in farthest-point order (first: row 0)."""
    m = X.shape[0]
    if m <= k:
        return np.arange(m)
    scale = np.maximum(np.ptp(X, axis=0), 1e-12)
    Y = X / scale
    chosen = [0]
    dmin = np.linalg.norm(Y - Y[0], axis=1)
    for _ in range(k - 1):
        j = int(np.argmax(dmin))
        if dmin[j] <= 0:
            break
        chosen.append(j)
        dmin = np.minimum(dmin, np.linalg.norm(Y - Y[j], axis=1))
    return np.array(chosen)


def discover_and_map(funcs, p, plane, u_range, v_range, n1: int, n2: int, *, samples=(8, 8), equilibrium_seeds=(),
                     known=(), t_max: float, ig: IntegrationSettings | None = None,
                     ds: DiscoverySettings | None = None, hits: int = DEFAULT_HITS, r_max: float = 1.0,
                     safety: float = DEFAULT_SAFETY, contraction: float = DEFAULT_CONTRACTION, tile: int = 256,
                     tile_hook=None, discovery: Discovery | None = None, progress=None, executor=None):
    """``attractors: auto`` end to end: discovery on a ``samples`` sub-grid (Newton from the seeds,
    recurrence from unresolved end states), the map of the n1 x n2 grid, then
    :func:`resolve_unresolved` on the map's own unresolved nodes.

    Returns (attractors, BasinMap, Discovery); ``BasinMap.rerun`` counts the nodes integrated
    again after a late discovery. ``tile_hook(attractors) -> (done_tiles, on_tile)``, called
    once the attractors of the map are known, supplies the tiles of a resumed run and the
    callback that keeps each finished tile (see :func:`.maps.basin_map`). ``discovery``: the
    result of the sub-grid discovery of an earlier, interrupted run of the same inputs (it is
    deterministic), used instead of repeating it. ``executor``: see :func:`.maps.basin_map`."""
    from .maps import basin_map

    ig = ig or IntegrationSettings()
    ds = ds or DiscoverySettings()
    t0 = time.perf_counter()
    m1, m2 = min(samples[0], n1), min(samples[1], n2)
    _, _, Xs = plane.grid(u_range, v_range, max(m1, 2), max(m2, 2))
    if discovery is None:
        disc = discover_attractors(funcs, p, Xs, known=known, equilibrium_seeds=equilibrium_seeds, r_max=r_max,
                                   ig=ig, ds=ds, hits=hits, safety=safety, contraction=contraction, progress=progress)
    else:
        disc = discovery
    atts = disc.attractors
    done_tiles, on_tile = tile_hook(atts, disc) if tile_hook is not None else (None, None)
    bm = basin_map(funcs, p, plane, u_range, v_range, n1, n2, atts, t_max=t_max, ig=ig, hits=hits, progress=progress,
                   tile=tile, done_tiles=done_tiles, on_tile=on_tile, executor=executor)
    _, _, X0 = plane.grid(u_range, v_range, n1, n2)
    atts, lab, t_end, x_end, late, rerun = resolve_unresolved(
        funcs, p, X0, bm.labels, bm.t_end, atts, t_max=t_max, ig=ig, ds=ds, hits=hits, r_max=r_max, safety=safety,
        contraction=contraction, x_end=bm.x_end, status=bm.status.reshape(-1), n_steps=bm.n_steps.reshape(-1),
        known_sets=disc.aperiodic, progress=progress)
    shape = bm.labels.shape
    bm.labels, bm.t_end, bm.x_end = lab.reshape(shape), t_end.reshape(shape), x_end
    bm.rerun = rerun
    disc.attractors = atts
    disc.notes += [f"from the map's unresolved nodes: {m}" for m in late.notes]
    disc.duplicates += late.duplicates
    disc.examined += late.examined
    disc.unsettled += late.unsettled
    disc.aperiodic += [s for s in late.aperiodic if not any(s is t for t in disc.aperiodic)]
    disc.elapsed = time.perf_counter() - t0 - bm.elapsed
    return atts, bm, disc
