"""Adaptive refinement of a basin map: resolved boundaries at a fraction of the cost of a fine
uniform grid.

The finest lattice has N_k = (n_k - 1) 2^L + 1 nodes per axis (n_k the coarse nodes, L the
levels); a node is integrated (until it enters a guaranteed neighbourhood, exactly as on a
uniform grid: :func:`.maps.integrate_tile`) only when needed:

* level 0: every coarse node;
* level l -> l + 1: a cell of the level-l lattice (side 2^(L-l) finest steps) is split into four
  when its four corner labels differ, or when a corner carries the label of an attractor
  reached by fewer than ``min_nodes`` integrated nodes (a small domain, e.g. the paper's
  "white areas" of the equilibrium at K_beta = 1.4, 1.8); its edge midpoints and centre are
  integrated (those not integrated yet), all the nodes of a level in one parallel run.

No label is inferred: a node not integrated has no label (``integrated`` is False there); for the
picture and the area fractions, the lattice nodes inside a cell whose corners all agree carry
that common label (``filled``). Cells never split have equal corner labels at their level, so a
domain smaller than a coarse cell that touches no coarse node can be missed: the coarse grid
sets the smallest domain that is sure to be seen, the levels the resolution of the boundaries.
No file I/O.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .maps import NodeProblem, local_executor, stop_set, tile_ranges
from .sections import DEFAULT_HITS, IntegrationSettings, SectionPlane

NOT_INTEGRATED = -9


@dataclass
class RefinedMap:
    """A refined map on the finest lattice u (N1,), v (N2,): ``labels`` (N2, N1) of the integrated
    nodes (NOT_INTEGRATED elsewhere), ``filled`` (labels spread over uniform cells, for images
    and area fractions), ``level`` (N2, N1) at which each node was integrated (-1: not)."""

    u: np.ndarray
    v: np.ndarray
    labels: np.ndarray
    filled: np.ndarray
    level: np.ndarray
    t_end: np.ndarray
    status: np.ndarray
    n_steps: np.ndarray
    elapsed: float
    levels: int
    coarse: tuple[int, int]
    nodes_per_level: list[int]
    computed: int = 0  # nodes integrated in this run (fewer than n_integrated when tiles were resumed)

    @property
    def integrated(self) -> np.ndarray:
        return self.level >= 0

    @property
    def n_integrated(self) -> int:
        return int(np.sum(self.integrated))

    @property
    def finest_cell(self) -> tuple[float, float]:
        return float(self.u[1] - self.u[0]), float(self.v[1] - self.v[0])


def _fill(labels, level, L, n1, n2) -> np.ndarray:
    """Labels spread into the cells whose corners agree, finest cells first (display only)."""
    N1, N2 = labels.shape[1], labels.shape[0]
    out = labels.copy()
    for lev in range(L, -1, -1):
        s = 2 ** (L - lev)
        for j in range(0, N2 - 1, s):
            for i in range(0, N1 - 1, s):
                c = (out[j, i], out[j, i + s], out[j + s, i], out[j + s, i + s])
                if c[0] != NOT_INTEGRATED and c[0] == c[1] == c[2] == c[3]:
                    blk = out[j:j + s + 1, i:i + s + 1]
                    blk[blk == NOT_INTEGRATED] = c[0]
    return out


def refined_map(funcs, p, plane: SectionPlane, u_range, v_range, n1: int, n2: int, levels: int, attractors, *,
                t_max: float, ig: IntegrationSettings | None = None, hits: int = DEFAULT_HITS, min_nodes: int = 8,
                tile: int = 256, progress=None, done_tiles=None, on_tile=None, executor=None) -> RefinedMap:
    """The refined map from an n1 x n2 coarse grid with ``levels`` halvings (module docstring).

    The nodes of each level go to ``executor(problem, todo, on_done)`` (default
    :func:`.maps.local_executor`) in tiles of ``tile`` nodes, keyed ``"L<level>_<tile>"``; each
    computed tile is passed to ``on_tile(key, arrays)`` (its arrays include ``rows``, the flat
    lattice indices k = j N1 + i of its nodes). ``done_tiles`` {key: arrays} of an interrupted
    run are taken as they are when their ``rows`` equal this run's (the nodes of a level depend
    only on the labels of the levels before it, so a resumed run asks for the same tiles);
    a tile whose rows differ is computed again."""
    ig = ig or IntegrationSettings()
    p = np.ascontiguousarray(p, dtype=np.float64)
    L = int(levels)
    N1, N2 = (n1 - 1) * 2 ** L + 1, (n2 - 1) * 2 ** L + 1
    u = np.linspace(float(u_range[0]), float(u_range[1]), N1)
    v = np.linspace(float(v_range[0]), float(v_range[1]), N2)
    stops = stop_set(attractors, hits) if attractors else None
    labels = np.full((N2, N1), NOT_INTEGRATED, dtype=np.int64)
    level = np.full((N2, N1), -1, dtype=np.int64)
    t_end = np.full((N2, N1), np.nan)
    status = np.full((N2, N1), -1, dtype=np.int64)
    steps = np.zeros((N2, N1), dtype=np.int64)
    t0 = time.perf_counter()
    per_level = []

    problem = NodeProblem(plane, u, v, p, stops, float(t_max), ig)
    execute = executor or local_executor(funcs)
    done_tiles = done_tiles or {}
    counted = {"computed": 0}

    def run(J, I, lev):
        rows = J * N1 + I
        todo = []
        state = {"done": 0}

        def put(key, res, a, b):
            labels[J[a:b], I[a:b]] = res["label"]
            t_end[J[a:b], I[a:b]] = res["t_end"]
            status[J[a:b], I[a:b]] = res["status"]
            steps[J[a:b], I[a:b]] = res["n_steps"]
            state["done"] += b - a
            if progress:
                progress(f"refinement level {lev}", state["done"], rows.size)

        spans = {}
        for t, (a, b) in enumerate(tile_ranges(rows.size, tile)):
            key = f"L{lev}_{t:06d}"
            spans[key] = (a, b)
            old = done_tiles.get(key)
            if old is not None and np.array_equal(old.get("rows", ()), rows[a:b]):
                put(key, old, a, b)
            else:
                todo.append((key, rows[a:b]))

        def on_done(key, res):
            a, b = spans[key]
            counted["computed"] += b - a
            if on_tile is not None:  # kept before the progress call, which may stop the run (an interrupt)
                on_tile(key, dict(res, rows=rows[a:b]))
            put(key, res, a, b)

        execute(problem, todo, on_done)
        level[J, I] = lev
        per_level.append(int(J.size))

    s = 2 ** L
    Jc, Ic = np.meshgrid(np.arange(0, N2, s), np.arange(0, N1, s), indexing="ij")
    run(Jc.ravel(), Ic.ravel(), 0)
    for lev in range(L):
        s = 2 ** (L - lev)
        h = s // 2
        vals, cnt = np.unique(labels[level >= 0], return_counts=True)
        small = {int(a) for a, c in zip(vals, cnt) if a >= 0 and c < min_nodes}
        jj, ii = np.meshgrid(np.arange(0, N2 - 1, s), np.arange(0, N1 - 1, s), indexing="ij")
        jj, ii = jj.ravel(), ii.ravel()
        c = np.stack([labels[jj, ii], labels[jj, ii + s], labels[jj + s, ii], labels[jj + s, ii + s]], axis=1)
        # only cells of this level whose corners were integrated (children of split cells)
        split = np.all(c != NOT_INTEGRATED, axis=1) & np.any(c != c[:, :1], axis=1)
        if small:
            split |= np.all(c != NOT_INTEGRATED, axis=1) & np.any(np.isin(c, list(small)), axis=1)
        jj, ii = jj[split], ii[split]
        new = set()
        for j, i in zip(jj.tolist(), ii.tolist()):
            for dj, di in ((0, h), (h, 0), (h, h), (h, s), (s, h)):
                if level[j + dj, i + di] < 0:
                    new.add((j + dj, i + di))
        if not new:
            per_level.append(0)
            continue
        J, I = (np.array(x, dtype=np.int64) for x in zip(*sorted(new)))
        run(J, I, lev + 1)
    elapsed = time.perf_counter() - t0
    filled = _fill(labels, level, L, n1, n2)
    rm = RefinedMap(u, v, labels, filled, level, t_end, status, steps, elapsed, L, (n1, n2), per_level)
    rm.computed = counted["computed"]
    return rm


def _counts(self) -> dict[int, int]:
    vals, cnt = np.unique(self.labels[self.integrated], return_counts=True)
    return {int(a): int(b) for a, b in zip(vals, cnt)}


def _fraction(self, label: int) -> float:
    """Area fraction of the section: lattice nodes of the filled map with this label."""
    return float(np.mean(self.filled == label))


def _mean_time(self, label: int) -> float:
    sel = self.integrated & (self.labels == label)
    return float(np.mean(self.t_end[sel])) if np.any(sel) else float("nan")


RefinedMap.counts = _counts
RefinedMap.fraction = _fraction
RefinedMap.mean_time = _mean_time
RefinedMap.n_nodes = property(lambda self: self.n_integrated)
RefinedMap.nodes_per_second = property(lambda self: self.n_integrated / self.elapsed if self.elapsed > 0 else 0.0)
RefinedMap.rerun = 0
