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
from .regions import pack_region, region_value, signed_distance, with_region

#: status of a run stopped after ``max_switches`` switches (chattering along the boundary)
CHATTERING = 100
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
    notes: list = field(default_factory=list)

    @property
    def n_switches(self) -> int:
        return int(self.switch_t.size)

    @property
    def converged(self) -> bool:
        return self.status == _it.ENTERED


def _integrator_kwargs(kw: dict) -> dict:
    allowed = {"method", "rtol", "atol", "max_steps", "bound", "h0", "hmax"}
    bad = set(kw) - allowed
    if bad:
        raise TypeError(f"unknown integrator options: {', '.join(sorted(bad))}")
    return kw


def scheduled_integrate(funcs, x0, p, schedule: Schedule, t_span, *, t_eval=None, converge=None,
                        **integrator) -> ScheduledTrajectory:
    """Integrate the scheduled loop over ``t_span`` (forward). ``converge``: an EllipsoidStop
    checked in the inside mode only (an invariant neighbourhood of the inside law's
    equilibrium lying in S: entering it ends the run as ENTERED). ``t_eval``: output times;
    without it every accepted step of every segment is returned."""
    kw = _integrator_kwargs(integrator)
    x = np.ascontiguousarray(x0, dtype=np.float64).ravel().copy()
    p = np.ascontiguousarray(p, dtype=np.float64).ravel()
    _check(schedule, x.size, p.size)
    t_cur, t1 = float(t_span[0]), float(t_span[1])
    if not t1 > t_cur:
        raise ValueError("scheduled integration runs forward: t_span[1] > t_span[0]")
    te = None if t_eval is None else np.ascontiguousarray(t_eval, dtype=np.float64).ravel()
    params = {m: schedule.params(p, m) for m in (INSIDE, OUTSIDE)}
    region = _it.RegionEvent(region_value)
    mode = int(schedule.initial_mode(x))
    ts, xs, ms = [], [], []
    sw_t, sw_x, sw_to = [], [], []
    sliding, last_switch = 0.0, t_cur
    n_rhs = n_steps = segments = 0
    while True:
        segments += 1
        stop = _it.StopSet(ellipsoids=converge if mode == INSIDE else None, region=region)
        n_ell = 0 if (converge is None or mode != INSIDE) else np.atleast_2d(converge.centers).shape[0]
        seg_te = None
        if te is not None:
            seg_te = te[te > t_cur] if segments > 1 else te[te >= t_cur]
        tr = _it.integrate(funcs, x, params[mode], (t_cur, t1), t_eval=seg_te, stop=stop, **kw)
        n_rhs += tr.n_rhs
        n_steps += tr.n_steps
        ts.append(tr.t)
        xs.append(tr.x)
        ms.append(np.full(tr.t.size, mode, dtype=np.int64))
        x = tr.x_final.copy()
        t_cur = tr.t_final
        switched = tr.status == _it.ENTERED and tr.attractor == n_ell
        if not switched:
            status, message = tr.status, tr.message
            if tr.status == _it.ENTERED:
                message = f"converged (entered the equilibrium's neighbourhood) at t = {t_cur:.6g}"
            break
        dwell = t_cur - last_switch
        if sw_t and dwell < schedule.slide_dwell:
            sliding += dwell
        last_switch = t_cur
        mode = OUTSIDE if mode == INSIDE else INSIDE
        sw_t.append(t_cur)
        sw_x.append(x.copy())
        sw_to.append(mode)
        if len(sw_t) >= schedule.max_switches:
            status = CHATTERING
            message = (f"chattering: {len(sw_t)} switches (max_switches) by t = {t_cur:.6g}, sliding time "
                       f"{sliding:.6g}")
            break
        if t_cur >= t1:
            status, message = _it.T_END, f"reached t_end at t = {t_cur:.6g}"
            break
    n = x.size
    return ScheduledTrajectory(
        t=np.concatenate(ts) if ts else np.zeros(0), x=np.vstack(xs) if xs else np.zeros((0, n)),
        mode=np.concatenate(ms) if ms else np.zeros(0, dtype=np.int64), status=int(status), message=message,
        t_final=float(t_cur), x_final=x, final_mode=mode, switch_t=np.asarray(sw_t, dtype=np.float64),
        switch_x=np.asarray(sw_x, dtype=np.float64).reshape(-1, n), switch_to=np.asarray(sw_to, dtype=np.int64),
        sliding_time=float(sliding), n_rhs=n_rhs, n_steps=n_steps, segments=segments)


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
    """Every row of X0 integrated from t = 0 by :func:`scheduled_integrate` semantics, in rounds:
    each round integrates all runs of one mode in parallel (:func:`integrate_ensemble`) until
    their next switch, convergence (``converge`` in the inside mode) or the end of the time
    left. Runs of one round share the longest time left; a run whose event falls after its own
    t_end is cut there (status T_END, time t_end, state the one at the event: a run that is
    still switching at t_end). Each run's switches and sliding time are counted as in the
    single run."""
    import time as _time

    kw = _integrator_kwargs(integrator)
    t_start = _time.perf_counter()
    X = np.array(np.atleast_2d(X0), dtype=np.float64, copy=True)
    p = np.ascontiguousarray(p, dtype=np.float64).ravel()
    N, n = X.shape
    _check(schedule, n, p.size)
    T = float(t_end)
    t = np.zeros(N)
    mode = schedule.initial_mode(X)
    active = np.ones(N, dtype=bool)
    status = np.full(N, -1, dtype=np.int64)
    n_sw = np.zeros(N, dtype=np.int64)
    last = np.zeros(N)
    slide = np.zeros(N)
    n_rhs = np.zeros(N, dtype=np.int64)
    n_steps = np.zeros(N, dtype=np.int64)
    params = {m: schedule.params(p, m) for m in (INSIDE, OUTSIDE)}
    region = _it.RegionEvent(region_value)
    rounds = 0
    while active.any():
        rounds += 1
        for m in (INSIDE, OUTSIDE):
            idx = np.nonzero(active & (mode == m))[0]
            if idx.size == 0:
                continue
            use_conv = converge is not None and m == INSIDE
            n_ell = np.atleast_2d(converge.centers).shape[0] if use_conv else 0
            stop = _it.StopSet(ellipsoids=converge if use_conv else None, region=region)
            left = T - t[idx]
            ens = _it.integrate_ensemble(funcs, X[idx], params[m], float(left.max()), stop=stop, chunk=chunk, **kw)
            n_rhs[idx] += ens.n_rhs
            n_steps[idx] += ens.n_steps
            late = ens.t > left * (1.0 + 1e-12)
            t_new = t[idx] + np.minimum(ens.t, left)
            X[idx] = ens.x
            t[idx] = t_new
            sw = (ens.status == _it.ENTERED) & (ens.attractor == n_ell) & ~late
            done = ~sw
            st = np.where(late, _it.T_END, ens.status)
            status[idx[done]] = st[done]
            active[idx[done]] = False
            k = idx[sw]
            dwell = t[k] - last[k]
            slide[k] += np.where((n_sw[k] > 0) & (dwell < schedule.slide_dwell), dwell, 0.0)
            last[k] = t[k]
            n_sw[k] += 1
            mode[k] = 1 - mode[k]
            chat = k[n_sw[k] >= schedule.max_switches]
            status[chat] = CHATTERING
            active[chat] = False
            tup = k[(t[k] >= T) & active[k]]
            status[tup] = _it.T_END
            active[tup] = False
        if progress:
            progress("scheduled ensemble", int(N - active.sum()), N)
    return ScheduledEnsemble(X, t, status, n_sw, slide, mode, n_rhs, n_steps, rounds,
                             _time.perf_counter() - t_start)


def status_text(status: int) -> str:
    if status == CHATTERING:
        return "chattering (max_switches reached)"
    if status == _it.ENTERED:
        return "converged"
    return _it.STATUS_NAMES.get(int(status), f"status {status}")
