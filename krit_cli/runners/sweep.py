"""Runner of ``sweep`` studies: model outputs (and central-difference derivatives) on a 1-D grid.

Output contract (what a model provides in ``Model.extras["outputs"]``; read by
:func:`krit_cli.models.base.model_outputs`)::

    {"names":    ("C_l", "C_n", ...),          # output names
     "units":    ("-", "-", ...),              # internal units (rad, rad/s, N, "-", ...)
     "function": f,                            # numba, compiled with signatures.RHS_SIG:
                                               #   f(u, p, out): out[k] = output k at inputs u, parameters p
     "inputs":   (Quantity(...), ...)}         # optional: the input vector u (default: the states, u = x)

or the short tuple ``(names, units, function)`` (inputs = states). The built-in fighter models
declare their aerodynamic coefficients this way (:mod:`krit_cli.models.aircraft.fighter`: eq. 2.5 at
beta' = 0; inputs alpha, beta, pw_hat = p_w b/2V, q_hat = q cbar/2V, rw_hat = r_w b/2V and, for
the 13-state ``fighter``, the actuator positions). A model without outputs sweeps its
right-hand side components ``f_<state>`` (u = x).

The grid loop and the differences run in one numba kernel (:func:`sweep_kernel`, explicit
signature, cached); the function is passed typed as ``RHS_TYPE``. No file I/O.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit, types

from ..models.base import ModelOutputs, Quantity, model_outputs, to_interface, to_internal  # noqa: F401
from ..numerics.core.derivatives import FD_STEP
from ..numerics.core.signatures import F64_1D, F64_2D, I64_1D, RHS_TYPE
from . import Progress, StudyResult, no_progress, register_runner, warn
from ._interrupt import stop

INPUT, PARAMETER = 0, 1


# ----------------------------------------------------------------------------------------------
# kernel


@njit(types.void(RHS_TYPE, F64_1D, F64_1D, types.int64, types.int64, F64_1D, I64_1D, I64_1D, F64_1D,
                 F64_2D, F64_2D), cache=True)
def sweep_kernel(fn, u0, p0, var_kind, var_index, grid, d_kind, d_index, d_step, values, derivs):
    """values[i, :] = f(u, p) with the swept variable at grid[i]; derivs[i, k*m:(k+1)*m] =
    (f(v_k + h) - f(v_k - h)) / 2h for derivative block k (variable kind/index d_kind[k], d_index[k];
    h = d_step[k], or FD_STEP max(1, |v_k|) when d_step[k] <= 0); m outputs."""
    n_out = values.shape[1]
    u = u0.copy()
    p = p0.copy()
    fp = np.empty(n_out)
    fm = np.empty(n_out)
    for i in range(grid.shape[0]):
        if var_kind == INPUT:
            u[var_index] = grid[i]
        else:
            p[var_index] = grid[i]
        out = values[i]
        fn(u, p, fp)
        for j in range(n_out):
            out[j] = fp[j]
        for k in range(d_kind.shape[0]):
            j0 = d_index[k]
            v = u[j0] if d_kind[k] == INPUT else p[j0]
            h = d_step[k] if d_step[k] > 0.0 else FD_STEP * max(1.0, abs(v))
            if d_kind[k] == INPUT:
                u[j0] = v + h
                fn(u, p, fp)
                u[j0] = v - h
                fn(u, p, fm)
                u[j0] = v
            else:
                p[j0] = v + h
                fn(u, p, fp)
                p[j0] = v - h
                fn(u, p, fm)
                p[j0] = v
            for j in range(n_out):
                derivs[i, k * n_out + j] = (fp[j] - fm[j]) / (2.0 * h)


# ----------------------------------------------------------------------------------------------
# result


def derivative_unit(out_unit: str, wrt_unit: str) -> str:
    """Internal unit of d(output)/d(wrt), e.g. '1/rad' for a coefficient per radian."""
    if wrt_unit in ("-", ""):
        return out_unit
    if out_unit in ("-", ""):
        return f"1/{wrt_unit}"
    return f"{out_unit}/{wrt_unit}"


@dataclass
class Column:
    """One CSV column: ``values`` in internal units ``unit``; outputs are written in interface units,
    derivatives in internal units (per rad for angles)."""

    name: str
    unit: str
    values: np.ndarray
    kind: str  # "output" or "derivative"
    of: str = ""
    wrt: str = ""

    @property
    def display_unit(self) -> str:
        from ..models.base import interface_unit

        return interface_unit(self.unit) if self.kind == "output" else self.unit

    @property
    def display_values(self) -> np.ndarray:
        return to_interface(self.values, self.unit) if self.kind == "output" else self.values

    def label(self) -> str:
        u = self.display_unit
        return self.name if u in ("-", "") else f"{self.name} [{u}]"


@dataclass
class SweepResult(StudyResult):
    study: Any
    model: Any
    outputs: ModelOutputs
    variable: Quantity  # the swept input or parameter (internal unit)
    variable_kind: str  # "input" or "parameter"
    grid: np.ndarray  # internal units
    u0: np.ndarray
    p0: np.ndarray
    columns: list[Column] = field(default_factory=list)
    regions: list[tuple[float, float]] = field(default_factory=list)  # shaded intervals [interface unit]

    def column(self, name: str) -> Column:
        for c in self.columns:
            if c.name == name:
                return c
        raise KeyError(f"no column '{name}' (columns: {', '.join(c.name for c in self.columns)})")

    @property
    def grid_interface(self) -> np.ndarray:
        return to_interface(self.grid, self.variable.unit)

    def summary(self) -> str:
        n_d = sum(1 for c in self.columns if c.kind == "derivative")
        text = (f"{len(self.grid)} grid points of {self.variable.name}, "
                f"{len(self.columns) - n_d} output(s), {n_d} derivative(s) ({self.outputs.source})")
        sh = self.study.plot.shade
        if sh is not None:
            iv = ", ".join(f"[{a:.4g}, {b:.4g}]" for a, b in self.regions) or "nowhere"
            text += f"; {sh.column} {'>' if sh.where == 'positive' else '<'} 0 on {iv} {self.variable.display_unit}"
        return text


def sign_regions(x: np.ndarray, y: np.ndarray, positive: bool = True) -> list[tuple[float, float]]:
    """Maximal intervals of x where y > 0 (or < 0), ends at the linearly interpolated zero crossings."""
    s = y if positive else -y
    inside = np.isfinite(s) & (s > 0)
    regions = []
    i, m = 0, len(x)
    while i < m:
        if not inside[i]:
            i += 1
            continue
        j = i
        while j + 1 < m and inside[j + 1]:
            j += 1
        lo = x[i] if i == 0 or not np.isfinite(s[i - 1]) else x[i - 1] + (x[i] - x[i - 1]) * (-s[i - 1]) / (s[i] - s[i - 1])
        hi = x[j] if j == m - 1 or not np.isfinite(s[j + 1]) else x[j] + (x[j + 1] - x[j]) * s[j] / (s[j] - s[j + 1])
        regions.append((float(lo), float(hi)))
        i = j + 1
    return regions


SWEEP_CHUNK = 2000  # rows per kernel call: an interrupt is seen between chunks


@register_runner("sweep")
def run(loaded, progress: Progress = no_progress) -> SweepResult:
    """Evaluate the study's outputs and derivatives on its grid (see module docstring)."""
    study, model = loaded.study, loaded.model
    outs = model_outputs(model)
    in_names = [q.name for q in outs.inputs]
    p0 = model.param_vector(study.parameters)
    u0 = np.array([q.default for q in outs.inputs], dtype=np.float64)
    for key, value in study.point.items():
        i = in_names.index(key)
        u0[i] = to_internal(float(value), outs.inputs[i].unit)

    def locate(name):
        if name in in_names:
            i = in_names.index(name)
            return INPUT, i, outs.inputs[i]
        i = model.param_index(name)
        return PARAMETER, i, model.parameters[i]

    s = study.sweep
    vkind, vindex, vq = locate(s.variable)
    grid = np.linspace(to_internal(s.range[0], vq.unit), to_internal(s.range[1], vq.unit), s.points)
    result = SweepResult(study, model, outs, vq, "input" if vkind == INPUT else "parameter", grid, u0, p0)

    d_kind, d_index, d_step, d_q = [], [], [], []
    for d in study.derivatives:
        k, i, q = locate(d.wrt)
        d_kind.append(k)
        d_index.append(i)
        d_step.append(to_internal(d.step, q.unit) if d.step is not None else -1.0)
        d_q.append(q)
    n_out = len(outs.names)
    values = np.empty((len(grid), n_out))
    derivs = np.empty((len(grid), max(1, len(d_kind)) * n_out))
    t0 = time.perf_counter()
    args = (np.array(d_kind, dtype=np.int64), np.array(d_index, dtype=np.int64), np.array(d_step, dtype=np.float64))
    u0c, p0c, gridc = np.ascontiguousarray(u0), np.ascontiguousarray(p0), np.ascontiguousarray(grid)
    done = 0
    for a in range(0, len(grid), SWEEP_CHUNK):  # rows are independent: any chunking gives the same values
        if stop(result):
            break
        progress("evaluating outputs (rows)", a, len(grid))
        b = min(len(grid), a + SWEEP_CHUNK)
        sweep_kernel(outs.function, u0c, p0c, vkind, vindex, gridc[a:b], *args, values[a:b], derivs[a:b])
        done = b
    result.timings["kernel"] = time.perf_counter() - t0
    progress("evaluating outputs (rows)", done, len(grid))
    if done < len(grid):  # interrupted: only the complete rows
        grid, values, derivs = grid[:done], values[:done], derivs[:done]
        result.grid = grid

    selected = study.outputs if study.outputs is not None else list(outs.names)
    for name in selected:
        j = outs.names.index(name)
        result.columns.append(Column(name, outs.units[j], values[:, j].copy(), "output"))
    for name, of, wrt, k in study.derivative_columns():
        j = outs.names.index(of)
        unit = derivative_unit(outs.units[j], d_q[k].unit)
        result.columns.append(Column(name, unit, derivs[:, k * n_out + j].copy(), "derivative", of, wrt))

    for c in result.columns:
        bad = int(np.count_nonzero(~np.isfinite(c.values)))
        if bad == len(grid):
            result.failures.append(f"column {c.name}: not finite at any grid point")
        elif bad:
            warn(result, f"column {c.name} is not finite at {bad} of {len(grid)} grid points; check its expression "
                 "or narrow the grid")
    sh = study.plot.shade
    if sh is not None:
        col = result.column(sh.column)
        x = result.grid_interface
        order = np.argsort(x)
        result.regions = sign_regions(x[order], col.values[order], sh.where == "positive")
    return result
