"""Where a tabulated aircraft is used outside the breakpoints of its tables (extrapolation).

``Model.extras["table_ranges"]`` (built by models/aircraft/tabulated.py) holds, per table, each
axis' variable (``alpha[deg]``, ``mach``, a control ...) and its smallest and largest breakpoint.
At a point (x, p) every axis variable is evaluated in the axis' unit (angles in radians unless
the axis says ``[deg]``; Mach number and dynamic pressure from the model's atmosphere) and
compared with that range. Axes on derived variables of the description are not checked.
"""

from __future__ import annotations

import math
from typing import NamedTuple


class OutOfRange(NamedTuple):
    table: str
    axis: str  # e.g. "alpha[deg]"
    value: float  # in the axis' unit
    lo: float
    hi: float


def _split(axis: str) -> tuple[str, str]:
    name, _, rest = axis.partition("[")
    return name.strip(), rest.rstrip("]").strip()


def axis_value(model, axis: str, x, p, aux_cache: dict) -> float | None:
    """Value of a table axis' variable at (x, p) in the axis' unit; None if it is not checked."""
    name, unit = _split(axis)
    tab = model.extras["tabulated"]
    g = tab.description.geometry
    st = {n: float(x[i]) for i, n in enumerate(model.state_names)}
    pn = model.param_names
    if name in ("alpha", "beta"):
        v = st[name]
    elif name == "abs_beta":
        v = abs(st["beta"])
    elif name in ("p", "q", "r", "V"):
        return st[name]
    elif name in ("phat", "rhat"):
        return g.b * st[name[0]] / (2.0 * st["V"])
    elif name == "qhat":
        return g.cbar * st["q"] / (2.0 * st["V"])
    elif name in ("mach", "qbar"):
        if "aux" not in aux_cache:
            aux_cache["aux"] = tab.aux(x, p)
        return float(aux_cache["aux"][name])
    elif name in pn:
        q = model.parameters[pn.index(name)]
        v = float(p[pn.index(name)])
        if q.unit != "rad":
            return v
    else:
        return None
    return math.degrees(v) if unit == "deg" else v


def out_of_range(model, x, p, rel_tol: float = 1e-9) -> list[OutOfRange]:
    """Every (table, axis) whose variable at (x, p) lies outside the table's breakpoints."""
    ranges = (model.extras or {}).get("table_ranges")
    if not ranges:
        return []
    cache: dict = {}
    out = []
    for table, axes in ranges.items():
        for axis, lo, hi in axes:
            v = axis_value(model, axis, x, p, cache)
            if v is None or not math.isfinite(v):
                continue
            slack = rel_tol * max(1.0, abs(lo), abs(hi))
            if v < lo - slack or v > hi + slack:
                out.append(OutOfRange(table, axis, v, lo, hi))
    return out


def range_warnings(model, hits: list[tuple[str, list[OutOfRange]]]) -> list[str]:
    """One line per axis variable and range: which tables, where (labels of the points), how far outside."""
    by_key: dict = {}
    for where, found in hits:
        for h in found:
            e = by_key.setdefault((h.axis, h.lo, h.hi), {"where": {}, "tables": {}, "min": h.value, "max": h.value})
            e["where"][where] = None
            e["tables"][h.table] = None
            e["min"], e["max"] = min(e["min"], h.value), max(e["max"], h.value)
    lines = []
    for (axis, lo, hi), e in by_key.items():
        name, unit = _split(axis)
        u = f" {unit}" if unit else ""
        where = list(e["where"])
        places = ", ".join(where[:3]) + (f" and {len(where) - 3} more" if len(where) > 3 else "")
        tables = list(e["tables"])
        tnames = ", ".join(tables[:4]) + (f" (+{len(tables) - 4})" if len(tables) > 4 else "")
        lines.append(f"{name} reaches {e['min']:.4g}..{e['max']:.4g}{u}, outside the range {lo:.4g}..{hi:.4g}{u} "
                     f"of table(s) {tnames} at {places}: values extrapolated (column 'extrapolated')")
    return lines
