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
    computed: int = 0  # nodes integrated in this run (fewer than n_nodes when tiles were resumed)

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


TILE_FIELDS = ("t_end", "status", "label", "x_end", "n_steps")


def tile_ranges(N: int, tile: int) -> list[tuple[int, int]]:
    """Node ranges [a, b) of the tiles of a map of N nodes (node order k = j n1 + i)."""
    tile = max(1, int(tile))
    return [(a, min(N, a + tile)) for a in range(0, N, tile)]


def integrate_tile(funcs, X0, p, stops, t_max: float, ig: IntegrationSettings) -> dict:
    """One tile of nodes integrated until each enters a neighbourhood: the arrays of
    ``TILE_FIELDS``. Each node's result does not depend on the other nodes of its tile (the
    ensemble integrates the rows independently), so any tiling gives the same map."""
    ens = _it.integrate_ensemble(funcs, X0, p, float(t_max), method=ig.method, rtol=ig.rtol, atol=ig.atol,
                                 bound=ig.bound, max_steps=ig.max_steps, stop=stops)
    return {"t_end": ens.t, "status": ens.status, "label": labels_from_ensemble(ens), "x_end": ens.x,
            "n_steps": ens.n_steps}


@dataclass
class NodeProblem:
    """What a tile of lattice nodes needs besides the model functions (small to pickle: a Dask
    worker receives it once): the plane, the lattice u (N1,), v (N2,), the parameters, the stop
    set of the neighbourhoods, t_max and the integrator settings. Node k is (u[k % N1], v[k // N1])."""

    plane: SectionPlane
    u: np.ndarray
    v: np.ndarray
    p: np.ndarray
    stops: object
    t_max: float
    ig: IntegrationSettings

    def states(self, rows) -> np.ndarray:
        rows = np.asarray(rows, dtype=np.int64)
        j, i = np.divmod(rows, self.u.shape[0])
        return np.ascontiguousarray(self.plane.point(self.u[i], self.v[j]))

    def compute(self, funcs, rows) -> dict:
        """The arrays of ``TILE_FIELDS`` of the nodes ``rows`` (:func:`integrate_tile`)."""
        return integrate_tile(funcs, self.states(rows), self.p, self.stops, self.t_max, self.ig)


def local_executor(funcs):
    """The local backend: ``run(problem, todo, on_done)`` computes each tile ``(key, rows)`` of
    ``todo`` in this process (numba threads over the nodes of a tile) and calls
    ``on_done(key, arrays)`` after each, in order. A cluster backend has the same signature
    (krit_cli.execution)."""

    def run(problem, todo, on_done):
        for key, rows in todo:
            on_done(key, problem.compute(funcs, rows))

    return run


def basin_map(funcs, p, plane: SectionPlane, u_range, v_range, n1: int, n2: int, attractors, *, t_max: float,
              ig: IntegrationSettings | None = None, hits: int = DEFAULT_HITS, progress=None,
              tile: int = 256, done_tiles=None, on_tile=None, executor=None) -> BasinMap:
    """Integrate every node of the n1 x n2 grid until it enters a neighbourhood (see module doc).

    The nodes go to the parallel ensemble integrator in tiles of ``tile`` nodes (see
    :func:`tile_ranges`). ``done_tiles`` {tile index: arrays of TILE_FIELDS} are taken as they
    are (a resumed run); ``on_tile(index, arrays)`` is called after each computed tile (the
    caller keeps it, e.g. on disk: no I/O here); ``progress(stage, done, total)`` after each
    tile. ``executor(problem, todo, on_done)`` runs the tiles (default :func:`local_executor`;
    a Dask cluster: krit_cli.execution); tiles may finish in any order, the map is the same.
    ``BasinMap.elapsed`` counts the computed tiles only."""
    ig = ig or IntegrationSettings()
    u = np.linspace(float(u_range[0]), float(u_range[1]), int(n1))
    v = np.linspace(float(v_range[0]), float(v_range[1]), int(n2))
    N = u.size * v.size
    n = plane.origin.shape[0]
    p = np.ascontiguousarray(p, dtype=np.float64)
    stops = stop_set(attractors, hits) if attractors else None
    problem = NodeProblem(plane, u, v, p, stops, float(t_max), ig)
    out = {"t_end": np.empty(N), "status": np.empty(N, dtype=np.int64), "label": np.empty(N, dtype=np.int64),
           "x_end": np.empty((N, n)), "n_steps": np.empty(N, dtype=np.int64)}
    done_tiles = done_tiles or {}
    t0 = time.perf_counter()
    ranges = tile_ranges(N, tile)
    todo = []
    state = {"computed": 0, "done": 0}

    def put(k, res):
        a, b = ranges[k]
        for key in TILE_FIELDS:
            out[key][a:b] = res[key]
        state["done"] += b - a
        if progress:
            progress("integrating the grid", state["done"], N)

    for k, (a, b) in enumerate(ranges):
        if k in done_tiles:
            put(k, done_tiles[k])
        else:
            todo.append((k, np.arange(a, b, dtype=np.int64)))

    def on_done(k, res):
        state["computed"] += ranges[k][1] - ranges[k][0]
        if on_tile is not None:  # kept before the progress call, which may stop the run (an interrupt)
            on_tile(k, res)
        put(k, res)

    (executor or local_executor(funcs))(problem, todo, on_done)
    elapsed = time.perf_counter() - t0
    shape = (len(v), len(u))
    bm = BasinMap(u, v, out["label"].reshape(shape), out["t_end"].reshape(shape), out["status"].reshape(shape),
                  out["x_end"], out["n_steps"].reshape(shape), elapsed)
    bm.computed = state["computed"]
    return bm
