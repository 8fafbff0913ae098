"""The scheduled ensemble as one call on a tile of starts: ``ensemble(starts, problem, options)``.

Every start is one run of :func:`krit_cli.numerics.scheduling.kernels.scheduled_core` inside a
single compiled ``prange`` loop over the tile (dynamic schedule in small chunks, so both cores
stay busy to the end although run lengths differ by 10x); its result depends only on the start
(its initial mode is taken from the start itself, no state is shared between runs), so a start
gives bit-identical results in any tile, in any order and on any number of threads. This is
the entry point a tiled backend (Dask) calls.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .switched import Schedule, ScheduledEnsemble, scheduled_ensemble


class EnsembleProblem(NamedTuple):
    """The scheduled loop: model functions, parameter vector (the gain's value is replaced by
    the schedule's), the schedule, and the convergence stop (EllipsoidStop of certified
    neighbourhoods of the inside law's equilibrium, checked in the inside mode) or None."""

    funcs: object
    p: np.ndarray
    schedule: Schedule
    converge: object = None


class EnsembleOptions(NamedTuple):
    """End time t_end [s] (runs start at t = 0), integrator options (method, rtol, atol, bound,
    max_steps, h0, hmax) and the prange chunk size."""

    t_end: float
    integrator: dict = {}
    chunk: int = 4


def ensemble(starts, problem: EnsembleProblem, options: EnsembleOptions) -> ScheduledEnsemble:
    """End states, end times, status (ENTERED = converged, T_END, CHATTERING, integrator
    failures), switches, sliding times, final modes and counters of every row of ``starts``
    (N, n); see :func:`krit_cli.numerics.scheduling.switched.scheduled_ensemble`."""
    X = np.ascontiguousarray(np.atleast_2d(starts), dtype=np.float64)
    return scheduled_ensemble(problem.funcs, X, problem.p, problem.schedule, float(options.t_end),
                              converge=problem.converge, chunk=int(options.chunk), **dict(options.integrator))
