"""Basin map on a section grid: the stop set of the guaranteed neighbourhoods and the label of
every node from integrating it until it enters one (Goman & Khramtsovsky 1998, sec. 3).

Labels: attractor index (equilibria first, then orbits), UNRESOLVED = -1 (t_max reached without
entering any neighbourhood), DIVERGED = -2 (|x_i| > bound), FAILED = -3 (integration failure:
step too small, step budget, non-finite right-hand side). No file I/O.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..trajectories import integrate as _it
from .sections import DEFAULT_HITS, DIVERGED, FAILED, UNRESOLVED, IntegrationSettings, SectionPlane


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
    rerun: int = 0  # nodes integrated again after a late discovery (discovery.resolve_unresolved)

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

    Nodes go to the parallel ensemble integrator in blocks of ``block`` (``progress(stage,
    done, total)`` is called after each block)."""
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
    for a in range(0, N, block):
        b = min(N, a + block)
        ens = _it.integrate_ensemble(funcs, X0[a:b], p, float(t_max), method=ig.method, rtol=ig.rtol, atol=ig.atol,
                                     bound=ig.bound, max_steps=ig.max_steps, stop=stops)
        t_end[a:b] = ens.t
        status[a:b] = ens.status
        lab[a:b] = labels_from_ensemble(ens)
        x_end[a:b] = ens.x
        steps[a:b] = ens.n_steps
        if progress:
            progress("integrating the grid", b, N)
    elapsed = time.perf_counter() - t0
    shape = (len(v), len(u))
    return BasinMap(u, v, lab.reshape(shape), t_end.reshape(shape), status.reshape(shape), x_end,
                    steps.reshape(shape), elapsed)


