"""The plane sampled point by point for a boundary study: ``regions`` (the attractor set at
every grid point, :func:`krit_cli.numerics.basins.census.attractor_census`) and ``surface``
(equilibrium continuations along x at several y). No file I/O.

Regions: the grid is walked row by row in a serpentine, so every point after the first has a
computed neighbour; the equilibrium starts from the previous point's, and the stable orbits of
the computed 4-neighbours are tracked into the point (a tracked orbit keeps its family
number). Families are then named in ascending order of their median peak-to-peak amplitude.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..models.base import to_interface, to_internal


@dataclass
class RegionPoint:
    i: int  # index along x
    j: int  # index along y
    x: float  # interface units
    y: float
    census: Any  # numerics Census


@dataclass
class RegionMap:
    variant: str
    xs: np.ndarray  # interface units
    ys: np.ndarray
    points: list[RegionPoint] = field(default_factory=list)
    family_names: dict = field(default_factory=dict)  # family number -> name
    amplitude_state: str = ""
    amplitude_index: int = 0
    elapsed: float = 0.0

    def attractor_set(self, pt: RegionPoint) -> str:
        """Name of the attractor set at a point, e.g. 'equilibrium + medium + large'."""
        c = pt.census
        names = (["equilibrium"] if c.eq_stable else []) + sorted(
            {self.family_names[o.family] for o in c.orbits}, key=self.family_order)
        return " + ".join(names) if names else "no attractor found"

    def family_order(self, name: str) -> int:
        order = list(self.family_names.values())
        return order.index(name) if name in order else len(order)

    def sets(self) -> list[str]:
        """Distinct attractor sets, in order of first appearance on the grid."""
        out = []
        for pt in self.points:
            s = self.attractor_set(pt)
            if s not in out:
                out.append(s)
        return out

    @property
    def unsettled(self) -> int:
        return sum(pt.census.unsettled for pt in self.points)


def _serpentine(nx: int, ny: int):
    for j in range(ny):
        cols = range(nx) if j % 2 == 0 else range(nx - 1, -1, -1)
        for i in cols:
            yield i, j


def _state_offsets(model, base, offsets: dict) -> np.ndarray:
    x = np.array(base, dtype=np.float64, copy=True)
    for key, value in offsets.items():
        k = model.state_index(key)
        x[k] += to_internal(float(value), model.states[k].unit)
    return x


def compute_regions(model, study, p_base, progress=None) -> RegionMap:
    """The attractor census on the ``regions`` grid of a boundary study, at parameters p_base
    (internal units, the chosen variant's) with the plane parameters set per point."""
    from ..numerics.basins.census import CensusSettings, attractor_census
    from ..numerics.basins.sections import IntegrationSettings

    rs = study.regions
    pl = study.plane
    ia, ib = model.param_index(pl.x.parameter), model.param_index(pl.y.parameter)
    ua, ub = model.parameters[ia].unit, model.parameters[ib].unit
    nx, ny = rs.grid
    xs = np.linspace(pl.x.range[0], pl.x.range[1], nx)
    ys = np.linspace(pl.y.range[0], pl.y.range[1], ny)
    variant = rs.variant or study.variant_list()[0].name
    rmap = RegionMap(variant, xs, ys, amplitude_state=rs.amplitude_name(),
                     amplitude_index=model.state_index(rs.amplitude_name()))
    ig = IntegrationSettings("dopri5", rs.rtol, rs.atol, 1e6, 1_000_000)
    cs = CensusSettings(t_transient=rs.t_transient, t_window=rs.t_window)
    x_eq = model.state_vector(rs.equilibrium) if rs.equilibrium else model.state_vector(None)
    done: dict = {}
    next_family = 0
    t0 = time.perf_counter()
    for k, (i, j) in enumerate(_serpentine(nx, ny)):
        if progress:
            progress(f"regions ({variant})", k, nx * ny)
        p = np.array(p_base, dtype=np.float64, copy=True)
        p[ia] = to_internal(float(xs[i]), ua)
        p[ib] = to_internal(float(ys[j]), ub)
        tracked = [o for nb in ((i - 1, j), (i + 1, j), (i, j - 1)) if nb in done for o in done[nb].census.orbits]
        census, next_family = attractor_census(model.funcs, p, x_eq, [_state_offsets(model, x_eq, s) for s in rs.starts],
                                               tracked=tracked, ig=ig, cs=cs, next_family=next_family,
                                               newton_tol=1e-10)
        if census.x_eq is not None:
            x_eq = census.x_eq
        pt = RegionPoint(i, j, float(xs[i]), float(ys[j]), census)
        done[(i, j)] = pt
        rmap.points.append(pt)
    rmap.points.sort(key=lambda q: (q.j, q.i))
    _merge_families(rmap)
    rmap.family_names = _name_families(rmap, rs.orbit_names)
    rmap.elapsed = time.perf_counter() - t0
    if progress:
        progress(f"regions ({variant})", nx * ny, nx * ny)
    return rmap


def _merge_families(rmap: RegionMap) -> None:
    """One number per family: the numbers a census found on one orbit are united (union-find)."""
    root: dict = {}

    def find(f):
        while root.get(f, f) != f:
            f = root[f]
        return f

    for pt in rmap.points:
        for a, b in pt.census.merged:
            ra, rb = find(a), find(b)
            if ra != rb:
                root[max(ra, rb)] = min(ra, rb)
    for pt in rmap.points:
        for o in pt.census.orbits:
            o.family = find(o.family)


def _name_families(rmap: RegionMap, names) -> dict:
    amps: dict = {}
    for pt in rmap.points:
        for o in pt.census.orbits:
            amps.setdefault(o.family, []).append(float(o.amplitude[rmap.amplitude_index]))
    order = sorted(amps, key=lambda f: float(np.median(amps[f])))
    return {f: (names[r] if r < len(names) else f"O{r + 1}") for r, f in enumerate(order)}


@dataclass
class SurfaceLine:
    y: float  # interface units
    branches: list  # numerics Branch objects (one per direction from the start)
    message: str = ""


def compute_surface(model, study, p_base, progress=None) -> list[SurfaceLine]:
    """Equilibrium continuations along the plane's x parameter at ``surface.lines`` values of y,
    each from Newton at ``surface.start_value`` (guess ``surface.start``), both ways from there."""
    from ..numerics.core.newton import newton_equilibrium
    from ..numerics.core.results import ContinuationSettings
    from ..numerics.equilibria import continue_equilibrium

    sf = study.surface
    pl = study.plane
    ia, ib = model.param_index(pl.x.parameter), model.param_index(pl.y.parameter)
    ua, ub = model.parameters[ia].unit, model.parameters[ib].unit
    lo, hi = (to_internal(v, ua) for v in pl.x.range)
    x_start = to_internal(sf.start_value, ua) if sf.start_value is not None else lo
    out = []
    for k, y in enumerate(np.linspace(pl.y.range[0], pl.y.range[1], sf.lines)):
        if progress:
            progress("surface", k, sf.lines)
        p = np.array(p_base, dtype=np.float64, copy=True)
        p[ib] = to_internal(float(y), ub)
        p[ia] = x_start
        nr = newton_equilibrium(model.funcs, model.state_vector(sf.start), p, tol=1e-10)
        if not nr.converged:
            out.append(SurfaceLine(float(y), [], f"Newton at the start did not converge (residual {nr.residual:.3g})"))
            continue
        line = SurfaceLine(float(y), [])
        for d in ((1, -1) if lo < x_start < hi else ((1,) if x_start <= lo else (-1,))):
            s = ContinuationSettings(ds=sf.ds, ds_max=sf.ds_max, max_points=sf.max_points, param_min=lo,
                                     param_max=hi, direction=d)
            br = continue_equilibrium(model.funcs, nr.x, p, ia, s, branch_id=2 * k + (d < 0),
                                      param_name=pl.x.parameter)
            line.branches.append(br)
            if br.status.name not in ("RANGE", "CLOSED"):
                line.message = f"line ended early: {br.status.name} {br.message}".strip()
        out.append(line)
    return out


def interface_state(model, name, values) -> np.ndarray:
    k = model.state_index(name)
    return np.asarray([to_interface(float(v), model.states[k].unit) for v in values])
