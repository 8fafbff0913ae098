"""Runner of ``spin_balance`` studies (figure 4a): balance curves through each seed spin and the
steady spins where they cross the nominal coefficients (:mod:`krit_cli.numerics.recovery.balance`).

Reduced coning rate (section 2(a)): p_w = (p cos alpha + r sin alpha) cos beta + q sin beta,
p_w b/2V. A spin is black when no real eigenvalue of df/dx has Re > tol (stable, or unstable in
an oscillatory mode only) and white otherwise (aperiodically unstable); tol as in
:mod:`krit_cli.numerics.core.stability`. No file I/O.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..models.base import to_internal
from . import Progress, StudyResult, no_progress, register_runner, warn
from ._interrupt import stop


@dataclass
class BalanceCurve:
    kind: str  # "pitch" (pitch-balance curve) or "roll/yaw"
    seed: int
    direction: int
    alpha: np.ndarray  # [rad]
    coning: np.ndarray  # p_w b/2V [-]
    points: np.ndarray  # (m, n+1) states and the free coefficient
    status: str


@dataclass
class Spin:
    x: np.ndarray
    coning: float
    eigenvalues: np.ndarray
    colour: str  # black | white
    side: str  # left | right
    residual: float


@dataclass
class SpinBalanceResult(StudyResult):
    study: Any
    model: Any
    p: np.ndarray
    curves: list = field(default_factory=list)
    spins: list = field(default_factory=list)

    def summary(self) -> str:
        n_b = sum(s.colour == "black" for s in self.spins)
        return f"{len(self.curves)} balance curves, {len(self.spins)} steady spins ({n_b} black, " \
               f"{len(self.spins) - n_b} white)"


def coning_rate(model, x, b):
    """p_w b/2V of the states x (internal units)."""
    i = {k: model.state_index(k) for k in ("alpha", "beta", "p", "q", "r", "V")}
    a, be = x[..., i["alpha"]], x[..., i["beta"]]
    pw = (x[..., i["p"]] * np.cos(a) + x[..., i["r"]] * np.sin(a)) * np.cos(be) + x[..., i["q"]] * np.sin(be)
    return pw * b / (2.0 * x[..., i["V"]])


def _spin(model, x, p, b):
    from ..numerics.core.stability import default_stability_tol

    ev = np.linalg.eigvals(model.jacobian(x, p)).astype(complex)
    tol = default_stability_tol(ev)
    white = bool(np.any((ev.real > tol) & (np.abs(ev.imag) <= tol)))
    c = float(coning_rate(model, x, b))
    return Spin(x, c, ev, "white" if white else "black", "right" if c > 0 else "left",
                float(np.max(np.abs(model.evaluate(x, p)))))


@register_runner("spin_balance")
def run(loaded, progress: Progress = no_progress) -> SpinBalanceResult:
    """Curves and spins (see module docstring)."""
    from ..numerics.core.newton import newton_equilibrium
    from ..numerics.recovery.balance import balance_branch, nominal_crossings

    study, model = loaded.study, loaded.model
    bs = study.balance
    p = model.param_vector(study.parameters)
    result = SpinBalanceResult(study, model, p)
    b = float(p[model.param_index(bs.span_parameter)])
    ia, ib = model.state_index("alpha"), model.state_index("beta")
    found = []
    t0 = time.perf_counter()
    jobs = [(i, kind, name, span, d) for i in range(len(study.seeds))
            for kind, name, span in (("roll/yaw", bs.pitch_parameter, bs.pitch_span),
                                     ("pitch", bs.yaw_parameter, bs.yaw_span)) for d in (1, -1)]
    seeds = []
    for seed in study.seeds:
        nr = newton_equilibrium(model.funcs, model.state_vector(seed.state), p)
        seeds.append(nr.x)
    for n_done, (i, kind, name, span, d) in enumerate(jobs):
        if stop(result):
            break
        progress("balance curves", n_done, len(jobs))
        k = model.param_index(name)
        span_i = float(to_internal(span, model.parameters[k].unit))
        br = balance_branch(model.funcs, seeds[i], p, k, span_i, d, ds=bs.ds, ds_max=bs.ds_max,
                            max_points=bs.max_points)
        X = br.points[:, :-1]
        result.curves.append(BalanceCurve(kind, i, d, X[:, ia].copy(), coning_rate(model, X, b), br.points, br.status.name))
        if not br.status.ok:
            warn(result, f"seed {i + 1}: the {kind} curve ({d:+d}) stopped early; raise balance max_points or move "
                 "the seed", f"seed {i + 1}, {kind} curve, direction {d:+d}: {br.status.name} {br.message}")
        for x in nominal_crossings(model.funcs, br.points, p, k):
            if abs(coning_rate(model, x, b)) < bs.min_coning or abs(x[ib]) > np.radians(bs.max_beta):
                continue
            if not any(np.max(np.abs(x[:6] - y[:6])) < 1e-6 for y in found):
                found.append(x)
    progress("balance curves", len(jobs), len(jobs))
    result.spins = sorted((_spin(model, x, p, b) for x in found), key=lambda s: (s.side, s.x[ia]))
    result.timings["curves"] = time.perf_counter() - t0
    return result
