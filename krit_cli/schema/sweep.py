"""Study kind ``sweep`` ("model inspection"): named model outputs over a 1-D grid.

One variable (an output input, e.g. ``alpha``, or a model parameter, e.g. ``phi_s``) runs over
an equispaced grid; every other input and parameter stays at the fixed point. Optional
derivatives of outputs with respect to another input or parameter are central differences
(e.g. C_l_beta = dC_l/dbeta at beta = 0, p_w = 0: figure 1 of Goman & Khramtsovsky 1998).

The outputs and their inputs come from the model (contract in :mod:`krit_cli.runners.sweep`, read by :func:`krit_cli.models.base.model_outputs`):
``Model.extras["outputs"]``, the built-in fighter's aerodynamic coefficients, or else the
right-hand side components ``f_<state>`` with the states as inputs.
"""

from __future__ import annotations

import re
from typing import Literal, Optional

from pydantic import Field, PositiveFloat, field_validator

from .common import Loc, StudyBase, Strict, unknown_name
from .registry import register_study

MAX_GRID = 1_000_000  # grid points (memory guard)
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class SweepBlock(Strict):
    """The swept variable and its grid."""

    variable: str = Field(..., description="an input of the outputs (e.g. alpha) or a model parameter (e.g. phi_s)")
    range: tuple[float, float] = Field(..., description="[start, end] [interface unit of the variable: deg for angles]")
    points: int = Field(91, ge=2, le=MAX_GRID, description="grid points, both ends included [count]")


class DerivativeSpec(Strict):
    """Central differences d(output)/d(wrt) at every grid point: (f(v + h) - f(v - h)) / 2h."""

    of: list[str] = Field(..., min_length=1, description="outputs differentiated")
    wrt: str = Field(..., description="input or parameter differentiated against")
    step: Optional[PositiveFloat] = Field(
        None,
        description="difference step h [interface unit of `wrt`: deg for angles]; "
        "default eps^(1/3) max(1, |v|) in internal units (v: the value of `wrt`)",
    )
    names: Optional[list[str]] = Field(
        None,
        description="column names, one per `of` entry (default '<output>_<wrt>', e.g. C_l_beta); "
        "values in internal units: output unit per internal unit of `wrt` (per rad for angles)",
    )

    @field_validator("names")
    @classmethod
    def _identifiers(cls, value):
        if value is not None:
            for v in value:
                if not _NAME.match(v):
                    raise ValueError(f"expected identifier-like column names, found '{v}'")
        return value


class ShadeSpec(Strict):
    """Shade the grid intervals where a column is positive (or negative), in every panel."""

    column: str = Field(..., description="an output or derivative column (e.g. C_l_beta)")
    where: Literal["positive", "negative"] = Field("positive", description="shade where column > 0 or < 0")


class SweepPlotSpec(Strict):
    groups: Optional[list[list[str]]] = Field(
        None, description="columns (outputs or derivative names) per panel; default: one panel per output/derivative group"
    )
    shade: Optional[ShadeSpec] = None
    title: Optional[str] = Field(None, description="figure title (default: study name)")


@register_study
class SweepStudy(StudyBase):
    """Model outputs (and their central-difference derivatives) along a 1-D grid of one variable."""

    kind: Literal["sweep"] = "sweep"
    sweep: SweepBlock
    point: dict[str, float] = Field(
        default_factory=dict,
        description="fixed values of the inputs of the outputs (states, or e.g. beta, pw_hat for the fighter) "
        "[interface units: deg, deg/s for angles]; unlisted inputs take their defaults; "
        "parameters go in `parameters`",
    )
    outputs: Optional[list[str]] = Field(None, min_length=1, description="outputs written and plotted (default: all)")
    derivatives: list[DerivativeSpec] = Field(default_factory=list)
    plot: SweepPlotSpec = Field(default_factory=SweepPlotSpec)

    def derivative_columns(self) -> list[tuple[str, str, str, int]]:
        """(column name, output, wrt, index of the derivative block) of every derivative."""
        cols = []
        for k, d in enumerate(self.derivatives):
            names = d.names or [f"{o}_{d.wrt}" for o in d.of]
            cols.extend((n, o, d.wrt, k) for n, o in zip(names, d.of))
        return cols

    def check(self, model) -> list[tuple[Loc, str]]:
        from ..models.base import model_outputs

        errors = super().check(model)
        outs = model_outputs(model)
        inputs = [q.name for q in outs.inputs]
        params = model.param_names
        variables = inputs + [n for n in params if n not in inputs]
        s = self.sweep
        if s.variable not in variables:
            errors.append((("sweep", "variable"),
                           f"unknown input or parameter '{s.variable}' of the outputs of model '{model.name}' "
                           f"(inputs: {', '.join(inputs)}; or a parameter)"))
        if not s.range[0] != s.range[1]:
            errors.append((("sweep", "range"), f"expected two different ends, found [{s.range[0]:g}, {s.range[1]:g}]"))
        for key in self.point:
            if key not in inputs:
                hint = " (a parameter: give it in `parameters`)" if key in params else ""
                errors.append((("point", key), unknown_name("input", key, model.name, inputs) + hint, "key"))
        if s.variable in self.point:
            errors.append((("point", s.variable), f"'{s.variable}' is the swept variable; remove it from `point`", "key"))
        if s.variable in self.parameters:
            errors.append((("parameters", s.variable),
                           f"'{s.variable}' is the swept variable; remove it from `parameters`", "key"))
        if self.outputs is not None:
            for i, o in enumerate(self.outputs):
                if o not in outs.names:
                    errors.append((("outputs", i), unknown_name("output", o, model.name, list(outs.names))))
        for k, d in enumerate(self.derivatives):
            for i, o in enumerate(d.of):
                if o not in outs.names:
                    errors.append((("derivatives", k, "of", i), unknown_name("output", o, model.name, list(outs.names))))
            if d.wrt not in variables:
                errors.append((("derivatives", k, "wrt"),
                               f"unknown input or parameter '{d.wrt}' (inputs: {', '.join(inputs)}; or a parameter)"))
            if d.names is not None and len(d.names) != len(d.of):
                errors.append((("derivatives", k, "names"),
                               f"expected {len(d.of)} names (one per `of` entry), found {len(d.names)}"))
        columns = [o for o in (self.outputs if self.outputs is not None else outs.names) if o in outs.names]
        seen = set(columns)
        for name, of, _, k in self.derivative_columns():
            if name in seen:
                errors.append((("derivatives", k), f"column '{name}' defined twice; give distinct `names`"))
            seen.add(name)
            if of in outs.names:
                columns.append(name)
        if self.plot.groups is not None:
            for i, g in enumerate(self.plot.groups):
                for j, c in enumerate(g):
                    if c not in columns:
                        errors.append((("plot", "groups", i, j),
                                       f"unknown column '{c}' (known: {', '.join(columns)})"))
        if self.plot.shade is not None and self.plot.shade.column not in columns:
            errors.append((("plot", "shade", "column"),
                           f"unknown column '{self.plot.shade.column}' (known: {', '.join(columns)})"))
        return errors
