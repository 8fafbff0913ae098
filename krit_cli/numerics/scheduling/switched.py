"""Gain schedules by region of two states: switched integration located at the region boundary,
hysteresis, chattering statistics, ensembles, and a smoothly blended right-hand side.

A schedule sets one model parameter p_k (the gain) to ``inside`` while (x_i, x_j) lies in the
region S and to ``outside`` otherwise (Goman & Khramtsovsky 1998, section 6: K_beta = 1.8 in S,
0.2 outside). With d the signed distance to the boundary of S (negative inside,
:mod:`.regions`) and a hysteresis band h >= 0 lying inside S, the mode follows

    outside -> inside  when d < -h        inside -> outside  when d > 0,

so the inside value is only ever used in S. Each mode is integrated with the gain as a
constant parameter by the model's own compiled rhs; the switch is a terminal region event
g(x, p) = -d (inside mode) or d + h (outside mode), located on the dense output by the
integrator (:class:`krit_cli.numerics.trajectories.integrate.RegionEvent`), and the run is
restarted from the located state with the other value. A switch thus happens at the boundary
(to the locator's tolerance), not at the next step end. Filippov sliding along the boundary
(h = 0, both vector fields pointing across it) shows as a rapid sequence of switches: every
dwell shorter than ``slide_dwell`` adds to the sliding time, and a run is stopped with status
:data:`CHATTERING` after ``max_switches`` switches.

Blend (:func:`blended_functions`): p_k = outside + (inside - outside) s(-d / w), s the C^1
smoothstep from 0 (d >= w/2) to 1 (d <= -w/2), a smooth rhs for continuation and for checks
of the switched law's limit w -> 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..trajectories import integrate as _it
from ..trajectories import common as _k
from . import kernels as _kern
from .regions import pack_region, region_value, signed_distance, with_region

#: status of a run stopped after ``max_switches`` switches (chattering along the boundary)
CHATTERING = _kern.CHATTERING
INSIDE = 1
OUTSIDE = 0


@dataclass
class Schedule:
    """Gain p[index] = ``inside`` in the region ``rings`` of states (i, j), ``outside`` elsewhere
    (internal units). ``hysteresis``: band width inside S (section coordinates). ``blend``:
    width of the smooth blend (used by :func:`blended_functions` only)."""

    index: int
    inside: float
    outside: float
    i: int
    j: int
    rings: list
    hysteresis: float = 0.0
    blend: float = 0.0
    slide_dwell: float = 1e-3
    max_switches: int = 1000

    def distance(self, X) -> np.ndarray:
        """Signed distance (negative inside S) of states X (..., n)."""
        X = np.asarray(X, dtype=np.float64)
        return signed_distance(self.rings, X[..., self.i], X[..., self.j])

    def initial_mode(self, X) -> np.ndarray:
        """INSIDE where d < 0 (the inside law is valid in all of S), else OUTSIDE."""
        return np.where(self.distance(X) < 0.0, INSIDE, OUTSIDE).astype(np.int64)

    def params(self, p, mode: int) -> np.ndarray:
        """Parameter vector of a mode, with the packed leaving (inside) / entering (outside) region."""
        q = np.array(p, dtype=np.float64, copy=True).ravel()
        if mode == INSIDE:
            q[self.index] = self.inside
            data = pack_region(self.rings, self.i, self.j, -1.0, 0.0)
        else:
            q[self.index] = self.outside
            data = pack_region(self.rings, self.i, self.j, 1.0, float(self.hysteresis))
        return with_region(q, data)


def _check(schedule: Schedule, n: int, n_p: int):
    if not (0 <= schedule.i < n and 0 <= schedule.j < n and schedule.i != schedule.j):
        raise ValueError(f"schedule states ({schedule.i}, {schedule.j}) invalid for {n} states")
    if not 0 <= schedule.index < n_p:
        raise ValueError(f"schedule parameter index {schedule.index} invalid for {n_p} parameters")
    if schedule.hysteresis < 0:
        raise ValueError("hysteresis must be >= 0")
    if not schedule.rings:
        raise ValueError("the schedule's region has no ring")


# ------------------------------------------------------------------------------------------
# One trajectory
# ------------------------------------------------------------------------------------------
@dataclass
class ScheduledTrajectory:
    """A switched run: samples ``t``, ``x`` and the ``mode`` in force at each sample; the switch
    times/states and the mode entered there; status (integrator codes or CHATTERING)."""

    t: np.ndarray
    x: np.ndarray
    mode: np.ndarray
    status: int
    message: str
    t_final: float
    x_final: np.ndarray
    final_mode: int
    switch_t: np.ndarray
    switch_x: np.ndarray
    switch_to: np.ndarray
    sliding_time: float
    n_rhs: int
    n_steps: int
    segments: int = 1
    total_switches: int = -1  # all switches (switch_t keeps the first max_recorded)
    notes: list = field(default_factory=list)

    @property
    def n_switches(self) -> int:
        return int(self.total_switches) if self.total_switches >= 0 else int(self.switch_t.size)

    @property
    def converged(self) -> bool:
        return self.status == _it.ENTERED


def _integrator_kwargs(kw: dict) -> dict:
    allowed = {"method", "rtol", "atol", "max_steps", "bound", "h0", "hmax"}
    bad = set(kw) - allowed
    if bad:
        raise TypeError(f"unknown integrator options: {', '.join(sorted(bad))}")
    return kw


def _arrays(funcs, schedule, p, converge, n, integrator):
    """(rhs, jac, has_jac, p_in, p_out, iopt, fopt, ellipsoid arrays) for the compiled loop."""
    kw = _integrator_kwargs(integrator)
    rhs, jac, has_jac = _it._unpack_funcs(funcs)
    p = np.ascontiguousarray(p, dtype=np.float64).ravel()
    _check(schedule, n, p.size)
    iopt, fopt = _it._options(kw.get("method", "dopri5"), kw.get("rtol", 1e-8), kw.get("atol", 1e-10),
                              kw.get("max_steps", 1_000_000), kw.get("h0"), kw.get("hmax"), kw.get("bound", 1e8),
                              True, 1, False, None)
    if converge is None:
        ell = (np.zeros((0, n)), np.zeros((0, n, n)), np.zeros(0))
    else:
        ell, _, _ = _it._stop_arrays(_it.StopSet(ellipsoids=converge), n)
    return (rhs, jac, has_jac, schedule.params(p, INSIDE), schedule.params(p, OUTSIDE), iopt, fopt, ell)


def scheduled_integrate(funcs, x0, p, schedule: Schedule, t_span, *, t_eval=None, converge=None,
                        max_recorded: int = 100_000, **integrator) -> ScheduledTrajectory:
    """Integrate the scheduled loop over ``t_span`` (forward). ``converge``: an EllipsoidStop
    checked in the inside mode only (an invariant neighbourhood of the inside law's
    equilibrium lying in S: entering it ends the run as ENTERED). ``t_eval``: output times
    (default 1001 equally spaced); samples stop at the run's end. The first ``max_recorded``
    switches are kept with their states (all are counted)."""
    x = np.ascontiguousarray(x0, dtype=np.float64).ravel().copy()
    n = x.size
    rhs, jac, has_jac, p_in, p_out, iopt, fopt, (ec, eP, el) = _arrays(funcs, schedule, p, converge, n, integrator)
    t0, t1 = float(t_span[0]), float(t_span[1])
    if not t1 > t0:
        raise ValueError("scheduled integration runs forward: t_span[1] > t_span[0]")
    te = np.linspace(t0, t1, 1001) if t_eval is None else np.ascontiguousarray(t_eval, dtype=np.float64).ravel()
    if te.size and (np.any(np.diff(te) < 0) or te[0] < t0 or te[-1] > t1):
        raise ValueError("t_eval must be increasing and inside t_span")
    out_t = np.empty(te.size)
    out_x = np.empty((te.size, n))
    out_m = np.empty(te.size, dtype=np.int64)
    cap = int(max_recorded)
    sw_t = np.empty(cap)
    sw_x = np.empty((cap, n))
    sw_to = np.empty(cap, dtype=np.int64)
    x_end = np.empty(n)
    stats = np.zeros(_k.ST_LEN, dtype=np.int64)
    res = np.zeros(2)
    mode0 = int(schedule.initial_mode(x))
    status, n_sw, mode = _kern.scheduled_single_entry(
        rhs, jac, has_jac, region_value, x, p_in, p_out, mode0, t0, t1, iopt, fopt, te, ec, eP, el,
        int(schedule.max_switches), float(schedule.slide_dwell), out_t, out_x, out_m, sw_t, sw_x, sw_to, x_end,
        stats, res)
    m = int(stats[_k.ST_NOUT])
    k = min(int(n_sw), cap)
    t_end, sliding = float(res[0]), float(res[1])
    if status == CHATTERING:
        message = f"chattering: {n_sw} switches (max_switches) by t = {t_end:.6g}, sliding time {sliding:.6g}"
    elif status == _it.ENTERED:
        message = f"converged (entered the equilibrium's neighbourhood) at t = {t_end:.6g}"
    else:
        message = _it.status_message(int(status), -1, t_end)
    tr = ScheduledTrajectory(t=out_t[:m].copy(), x=out_x[:m].copy(), mode=out_m[:m].copy(), status=int(status),
                             message=message, t_final=t_end, x_final=x_end, final_mode=int(mode),
                             switch_t=sw_t[:k].copy(), switch_x=sw_x[:k].copy(), switch_to=sw_to[:k].copy(),
                             sliding_time=sliding, n_rhs=int(stats[_k.ST_NRHS]), n_steps=int(stats[_k.ST_NSTEPS]),
                             segments=int(n_sw) + 1, total_switches=int(n_sw))
    return tr


# ------------------------------------------------------------------------------------------
# Ensembles
# ------------------------------------------------------------------------------------------
@dataclass
class ScheduledEnsemble:
    """Ends of N switched runs: ``x`` (N, n), ``t`` (N,) (time of the end), ``status`` (N,)
    (ENTERED = converged, T_END = not within t_end, CHATTERING, or an integrator failure),
    ``n_switches``, ``sliding_time``, ``final_mode``, ``n_rhs``, ``n_steps``, ``rounds``."""

    x: np.ndarray
    t: np.ndarray
    status: np.ndarray
    n_switches: np.ndarray
    sliding_time: np.ndarray
    final_mode: np.ndarray
    n_rhs: np.ndarray
    n_steps: np.ndarray
    rounds: int
    elapsed: float = 0.0

    @property
    def converged(self) -> np.ndarray:
        return self.status == _it.ENTERED


def scheduled_ensemble(funcs, X0, p, schedule: Schedule, t_end: float, *, converge=None, chunk: int = 4,
                       progress=None, **integrator) -> ScheduledEnsemble:
    """Every row of X0 integrated from t = 0 to ``t_end`` as :func:`scheduled_integrate` does
    (same compiled loop, in parallel over numba threads; no samples kept)."""
    import time as _time

    import numba

    t_start = _time.perf_counter()
    X = np.ascontiguousarray(np.atleast_2d(X0), dtype=np.float64)
    N, n = X.shape
    rhs, jac, has_jac, p_in, p_out, iopt, fopt, (ec, eP, el) = _arrays(funcs, schedule, p, converge, n, integrator)
    mode0 = np.ascontiguousarray(schedule.initial_mode(X), dtype=np.int64)
    X_end = np.empty((N, n))
    t_out = np.empty(N)
    status = np.empty(N, dtype=np.int64)
    n_sw = np.empty(N, dtype=np.int64)
    slide = np.empty(N)
    fmode = np.empty(N, dtype=np.int64)
    stats = np.zeros((N, _k.ST_LEN), dtype=np.int64)
    old = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(max(1, min(chunk, N // (4 * numba.get_num_threads()) or 1)))
    try:
        _kern.scheduled_ensemble_entry(rhs, jac, has_jac, region_value, X, p_in, p_out, mode0, float(t_end), iopt,
                                       fopt, ec, eP, el, int(schedule.max_switches), float(schedule.slide_dwell),
                                       X_end, t_out, status, n_sw, slide, fmode, stats)
    finally:
        numba.set_parallel_chunksize(old)
    if progress:
        progress("scheduled ensemble", N, N)
    return ScheduledEnsemble(X_end, t_out, status, n_sw, slide, fmode, stats[:, _k.ST_NRHS].copy(),
                             stats[:, _k.ST_NSTEPS].copy(), 1, _time.perf_counter() - t_start)


def status_text(status: int) -> str:
    if status == CHATTERING:
        return "chattering (max_switches reached)"
    if status == _it.ENTERED:
        return "converged"
    return _it.STATUS_NAMES.get(int(status), f"status {status}")


# ------------------------------------------------------------------------------------------
# Smooth blend
# ------------------------------------------------------------------------------------------
def blended_functions(funcs, schedule: Schedule, p, width: float | None = None):
    """(ModelFunctions, parameter vector) of x' = f(x, p(x)) with the blended gain

        p_k(x) = outside + (inside - outside) s(1/2 - d(x)/w),  s(z) = 3z^2 - 2z^3 on [0, 1],

    (C^1 in x; the inside value where d <= -w/2, the outside value where d >= w/2), w = ``width``
    or ``schedule.blend``. The rhs is compiled for this schedule (not cached on disk: it closes
    over the model's rhs); its Jacobian is left to finite differences. The returned parameter
    vector carries the packed region: use it with any solver (continuation of equilibria of the
    blended loop, integration without events)."""
    from numba import njit

    from ..core.derivatives import missing_jacobian
    from ..core.signatures import RHS_SIG, ModelFunctions
    from .regions import signed_distance_packed

    w = float(schedule.blend if width is None else width)
    if not w > 0:
        raise ValueError("the blend width must be positive")
    rhs0 = getattr(funcs, "funcs", funcs)[0]
    k, i, j = int(schedule.index), int(schedule.i), int(schedule.j)
    g_in, g_out = float(schedule.inside), float(schedule.outside)

    @njit(RHS_SIG)
    def rhs(x, p, out):
        o = int(p[p.shape[0] - 1])
        d = signed_distance_packed(x[i], x[j], p, o)
        z = min(1.0, max(0.0, 0.5 - d / w))
        q = p.copy()
        q[k] = g_out + (g_in - g_out) * z * z * (3.0 - 2.0 * z)
        rhs0(x, q, out)

    q = with_region(np.asarray(p, dtype=np.float64), pack_region(schedule.rings, i, j, 1.0, 0.0))
    return ModelFunctions(rhs, missing_jacobian, False), q
