"""Recovery control by projected steepest descent of W along the equilibrium manifold
(Goman & Khramtsovsky 1998, section 5, eqs. 5.2-5.3), with dynamic jumps at folds.

One step from an equilibrium (x, delta) of F(x, delta) = 0:

1. the reduced gradient g = W_delta - W_x F_x^{-1} F_delta (:mod:`.kernels`);
2. the control step of eq. (5.3) in the metric of the per-step rates r_j:
   d_j = -k r_j^2 g_j, components that would leave [lower_j, upper_j] from a bound set to 0
   (projection), the step scaled so that max_j |d_j| / r_j <= 1 and clipped to the bounds;
3. predictor x + dx/d(delta) d, Newton corrector at delta + d (tolerance ``newton_tol``);
4. the step is accepted when Newton converged in at most ``max_corrector`` iterations close to
   the predictor, det F_x kept its sign, no real eigenvalue crossed into Re > 0, the
   oscillatory growth rate stays below ``oscillatory_growth`` and W decreased by at least
   1e-4 of the predicted decrease (Armijo); then k grows by ``grow``, else it shrinks by
   ``shrink`` and the step is retried.

A rejection for a lost equilibrium (Newton, det sign, new real unstable eigenvalue) tries to
locate a fold on the line delta + s d (:func:`.fold.locate_fold`); a fold ahead within the
trial step is a point of the path (phase "fold"), and the jump (:mod:`.jump`) integrates from
it with the controls frozen ``overshoot`` of a rate step beyond the fold until a guaranteed
neighbourhood of a stable equilibrium is entered; the descent goes on from that equilibrium.

Ends: W <= ``w_level``, rotation sqrt(p^2 + q^2 + r^2) <= ``rotation_rate``, a control on its
bound (``stop_at_bound``), a stationary point (max_j |r_j g_j| <= ``gradient_tol`` W_0 after
projection), the step budget; failures: the step shrank below ``min_step`` with no fold
(stalled), a jump that found no stable equilibrium in its time limit. No I/O.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from ..core.newton import newton_entry
from ..core.stability import default_stability_tol, stability_class
from .fold import locate_fold
from .jump import JumpResult, JumpSettings, jump_to_equilibrium
from .kernels import point_entry

ENDS_OK = ("minimum", "level", "rotation", "bound", "budget")


@dataclass
class DescentSettings:
    rates: np.ndarray  # (m,) largest change of each control per step [internal units]
    lower: np.ndarray  # (m,)
    upper: np.ndarray  # (m,)
    max_steps: int = 400
    newton_tol: float = 1e-10
    max_corrector: int = 8
    grow: float = 1.5
    shrink: float = 0.25
    min_step: float = 1e-13  # fraction of the rate step below which the descent has stalled
    max_rejections: int = 40  # consecutive rejected trial steps: stalled
    gradient_tol: float = 1e-10
    w_level: float = -np.inf
    rotation_index: Optional[np.ndarray] = None  # indices of p, q, r in x
    rotation_rate: float = -1.0  # [rad/s]; < 0: not an end condition
    stop_at_bound: bool = False
    oscillatory_growth: float = 0.0  # allowed max Re of a complex pair [1/time]
    overshoot: float = 0.02  # fraction of a rate step beyond a fold where the jump starts
    oscillatory_jump_step: float = 0.05  # trial step (rate units) at which an oscillatory rejection jumps
    jump: JumpSettings = field(default_factory=JumpSettings)


@dataclass
class PathPoint:
    step: int
    phase: str  # start | descent | fold | jump
    x: np.ndarray
    controls: np.ndarray  # (m,) internal units
    W: float
    gradient: np.ndarray  # (m,) reduced gradient
    eigenvalues: np.ndarray
    stability: int  # numerics.core.stability code
    residual: float
    det_sign: float


@dataclass
class JumpRecord:
    after_step: int
    controls: np.ndarray
    x_start: np.ndarray
    result: JumpResult
    cause: str = "fold"


@dataclass
class RecoveryPath:
    points: list = field(default_factory=list)
    jumps: list = field(default_factory=list)
    end: str = ""  # one of ENDS_OK, or "stalled", "jump failed", "start"
    message: str = ""
    warnings: list = field(default_factory=list)
    step_seconds: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.end in ENDS_OK


class _Point:
    """The evaluated equilibrium (work arrays of :func:`kernels.point_entry`)."""

    def __init__(self, funcs, wfun, x, p, idx):
        n, m = x.size, idx.size
        self.x, self.p = x, p
        self.J = np.empty((n, n))
        self.Xd = np.empty((n, m))
        self.g = np.empty(m)
        self.ev = np.empty(n, dtype=np.complex128)
        rhs, jac, has_jac = funcs
        self.ok, self.W, self.det_sign, self.logdet = point_entry(rhs, jac, has_jac, wfun, x, p, idx, self.J,
                                                                  self.Xd, self.g, self.ev)
        tol = default_stability_tol(self.ev)
        self.stability = int(stability_class(self.ev, tol)) if np.all(np.isfinite(self.ev)) else -1
        real = np.abs(self.ev.imag) <= tol
        self.n_real_unstable = int(np.sum((self.ev.real > tol) & real))
        self.growth = float(np.max(self.ev.real[~real], initial=-np.inf))


def reduced_gradient(funcs, wfun, x, p, idx):
    """(g, dx/d(delta), W) at the equilibrium (x, p) for the parameters ``idx`` (eq. 5.3)."""
    pt = _Point(funcs, wfun, np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(p, dtype=np.float64),
                np.asarray(idx, dtype=np.int64))
    return pt.g.copy(), pt.Xd.copy(), float(pt.W)


def _record(path, step, phase, pt, idx, res):
    path.points.append(PathPoint(step, phase, pt.x.copy(), pt.p[idx].copy(), float(pt.W), pt.g.copy(),
                                 pt.ev.copy(), pt.stability, float(res), float(pt.det_sign)))


def _direction(pt, idx, st, k):
    """The projected, capped control step (see module doc) and its size in rate units."""
    u = pt.p[idx]
    g = pt.g.copy()
    at_lo = (u <= st.lower) & (g > 0)
    at_hi = (u >= st.upper) & (g < 0)
    g[at_lo | at_hi] = 0.0
    d = -k * st.rates**2 * g
    size = float(np.max(np.abs(d) / st.rates)) if d.size else 0.0
    if size > 1.0:
        d /= size
        size = 1.0
    d = np.clip(u + d, st.lower, st.upper) - u
    return d, g, size


def _newton(funcs, x, p, st):
    rhs, jac, has_jac = funcs
    x = x.copy()
    conv, res, it = newton_entry(rhs, jac, has_jac, x, p, st.newton_tol, st.max_corrector)
    return x, bool(conv), float(res), int(it)


def _end_reached(pt, g_proj, st, w0, idx) -> str:
    if pt.W <= st.w_level:
        return "level"
    if st.rotation_rate >= 0 and st.rotation_index is not None:
        if float(np.sqrt(np.sum(pt.x[st.rotation_index] ** 2))) <= st.rotation_rate:
            return "rotation"
    if st.stop_at_bound:
        u = pt.p[idx]
        if np.any(u <= st.lower) or np.any(u >= st.upper):
            return "bound"
    if float(np.max(np.abs(st.rates * g_proj), initial=0.0)) <= st.gradient_tol * max(abs(w0), 1e-300):
        return "minimum"
    return ""


def descend(funcs, wfun, x0, p0, idx, st: DescentSettings, progress: Callable | None = None) -> RecoveryPath:
    """The recovery path from the equilibrium near (x0, p0), moving the parameters ``idx``."""
    import time

    idx = np.asarray(idx, dtype=np.int64)
    path = RecoveryPath()
    p = np.ascontiguousarray(p0, dtype=np.float64).copy()
    x, conv, res, _ = _newton(funcs, np.ascontiguousarray(x0, dtype=np.float64), p, st)
    if not conv:
        path.end, path.message = "start", f"the start is not an equilibrium: Newton residual {res:.3g}"
        return path
    pt = _Point(funcs, wfun, x, p, idx)
    if not pt.ok:
        path.end, path.message = "start", "F_x is singular at the start equilibrium"
        return path
    _record(path, 0, "start", pt, idx, res)
    w0 = pt.W
    k = None
    step = 0
    rejected = 0
    while True:
        d, g_proj, _ = _direction(pt, idx, st, 1.0)
        end = _end_reached(pt, g_proj, st, w0, idx)
        if end:
            path.end = end
            break
        if step >= st.max_steps:
            path.end, path.message = "budget", f"step budget of {st.max_steps} reached"
            break
        if k is None:  # first step at the rate cap
            k = 1.0 / max(float(np.max(np.abs(st.rates * g_proj))), 1e-300)
        t0 = time.perf_counter()
        new, outcome = _try_step(funcs, wfun, pt, idx, st, k, path, step)
        path.step_seconds.append(time.perf_counter() - t0)
        rejected = 0 if outcome == "accepted" or outcome.startswith("jumped") else rejected + 1
        if outcome == "accepted":
            step += 1
            pt = new
            k *= st.grow
            if progress:
                progress("descending", step, st.max_steps)
            continue
        if outcome.startswith("jumped"):
            step = path.points[-1].step
            pt = new
            k = None
            continue
        if outcome.startswith("failed"):
            path.end = "jump failed"
            path.message = outcome.split(":", 1)[1].strip()
            break
        k *= st.shrink
        dn, _, size = _direction(pt, idx, st, k)
        if size < st.min_step or rejected > st.max_rejections:
            path.end = "stalled"
            path.message = (f"the descent stalled after step {step}: {rejected} trial steps rejected in a row, "
                            f"the last {size:.3g} of the rate step (last rejection: {outcome})")
            break
    return path


def _try_step(funcs, wfun, pt, idx, st, k, path, step):
    """One trial step: (new point, "accepted" | "jumped" | "failed: ..." | rejection reason)."""
    d, g_proj, size = _direction(pt, idx, st, k)
    p_new = pt.p.copy()
    p_new[idx] += d
    x_pred = pt.x + pt.Xd @ d
    x_new, conv, res, it = _newton(funcs, x_pred, p_new, st)
    reason = ""
    if not conv:
        reason = "newton"
    elif np.max(np.abs(x_new - x_pred)) > max(0.5 * np.max(np.abs(x_pred - pt.x)), 1e3 * st.newton_tol):
        reason = "newton"  # converged, but not to the continued equilibrium
    new = None
    if not reason:
        new = _Point(funcs, wfun, x_new, p_new, idx)
        if not new.ok or new.det_sign != pt.det_sign:
            reason = "det"
        elif new.n_real_unstable > pt.n_real_unstable:
            reason = "aperiodic"
        elif new.growth > st.oscillatory_growth:
            reason = "oscillatory"
        elif new.W > pt.W + 1e-4 * float(pt.g @ d):
            reason = "armijo"
    if not reason:
        if new.growth > 0:
            _note_oscillatory(path, step + 1, new.growth, st.oscillatory_growth)
        _record(path, step + 1, "descent", new, idx, res)
        return new, "accepted"
    if reason in ("newton", "det", "aperiodic"):
        return _fold_and_jump(funcs, wfun, pt, idx, st, d, size, path, step, reason)
    if reason == "oscillatory" and size <= st.oscillatory_jump_step:
        path.warnings.append(f"step {step + 1}: oscillatory growth rate {new.growth:.4g} above the allowed "
                             f"{st.oscillatory_growth:g}: dynamic jump with the controls frozen")
        return _jump(funcs, wfun, pt.x, p_new, idx, st, path, step, "oscillatory instability")
    return None, reason


def _note_oscillatory(path, step, growth, allowed):
    """One warning per run of consecutive oscillatory-unstable steps (first, last step, largest growth)."""
    last = path.warnings[-1] if path.warnings else ""
    tag = "oscillatory instability crossed"
    if tag in last and path.points and path.points[-1].step == step - 1 and path.points[-1].stability == 2:
        first = int(last.split()[1].split("-")[0])
        old = float(last.rsplit("growth rate ", 1)[1].split()[0])
        path.warnings[-1] = (f"steps {first}-{step}: {tag} (largest growth rate {max(old, growth):.4g} 1/s <= "
                             f"allowed {allowed:g})")
    else:
        path.warnings.append(f"steps {step}-{step}: {tag} (largest growth rate {growth:.4g} 1/s <= allowed {allowed:g})")


def _fold_and_jump(funcs, wfun, pt, idx, st, d, size, path, step, reason):
    """Locate a fold ahead on the line of the trial step; if found, record it and jump."""
    if size <= 0:
        return None, reason
    dn = d / size  # a full rate step in the direction of d
    fp = locate_fold(funcs, pt.x, pt.p, idx, dn, s0=0.0, tol=st.newton_tol)
    if not fp.ok or not (-1e-12 <= fp.s <= 1.5 * size):
        return None, reason
    p_fold = pt.p.copy()
    p_fold[idx] += fp.s * dn
    fpt = _Point(funcs, wfun, fp.x, p_fold, idx)
    _record(path, step + 1, "fold", fpt, idx, fp.residual)
    if fpt.growth > 0 or fpt.n_real_unstable > pt.n_real_unstable:
        path.warnings.append(f"step {step + 1}: at the fold another eigenvalue is unstable (max Re "
                             f"{float(np.max(fpt.ev.real)):.4g}): stability was lost between the last step and the fold")
    p_jump = p_fold.copy()
    p_jump[idx] = np.clip(p_jump[idx] + st.overshoot * dn, st.lower, st.upper)
    return _jump(funcs, wfun, fp.x, p_jump, idx, st, path, step, "fold")


def _jump(funcs, wfun, x_start, p_jump, idx, st, path, step, cause):
    """Integrate from ``x_start`` at the frozen controls ``p_jump``; record the jump and its end point."""
    jr = jump_to_equilibrium(funcs, x_start, p_jump, st.jump)
    path.jumps.append(JumpRecord(step + 1, p_jump[idx].copy(), np.array(x_start, dtype=float), jr, cause))
    if not jr.ok:
        return None, f"failed: jump after the {cause} at step {step + 1}: {jr.message}"
    x_eq, conv, res, _ = _newton(funcs, jr.x_equilibrium, p_jump, st)
    new = _Point(funcs, wfun, x_eq, p_jump, idx)
    _record(path, path.points[-1].step + 1, "jump", new, idx, res)
    return new, "jumped"
