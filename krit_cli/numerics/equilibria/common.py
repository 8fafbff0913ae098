"""Shared parts of equilibrium continuation: the settings-vector layout, the notes the kernel returns,
the turn limit, and :func:`settings_vector` (ContinuationSettings -> float vector)."""

from __future__ import annotations

import numpy as np
from numba import types

from ..core.results import ContinuationSettings, SpecialKind


I64_2D = types.int64[:, ::1]

# indices into the settings vector passed to numba
S_DS, S_DSMIN, S_DSMAX, S_MAXPTS, S_TOL, S_MAXIT, S_PMIN, S_PMAX = 0, 1, 2, 3, 4, 5, 6, 7
S_BOUND, S_GROW, S_LP, S_BP, S_HB, S_LOCTOL, S_WEIGHT, S_DIR = 8, 9, 10, 11, 12, 13, 14, 15
N_SETTINGS = 16

# notes returned by the core (why RANGE etc.)
NOTE_NONE = 0
NOTE_LANDED = 1  # landed exactly on the window end
NOTE_LANDING_FAILED = 2  # crossed the window end, Newton at the end value failed
NOTE_STATE_BOUND = 3
NOTE_START_OUTSIDE = 4
NOTE_START_SINGULAR = 5  # tangent at the start undefined (singular bordered matrix)

COS_MAX_TURN = 0.8  # reject steps whose tangent turns by more than acos(0.8) ~ 37 deg


def settings_vector(s: ContinuationSettings) -> np.ndarray:
    v = np.empty(N_SETTINGS)
    v[S_DS] = s.ds
    v[S_DSMIN] = s.ds_min
    v[S_DSMAX] = s.ds_max
    v[S_MAXPTS] = s.max_points
    v[S_TOL] = s.newton_tol
    v[S_MAXIT] = s.max_newton_iter
    v[S_PMIN] = s.param_min
    v[S_PMAX] = s.param_max
    v[S_BOUND] = s.state_bound
    v[S_GROW] = s.step_growth
    v[S_LP] = 1.0 if s.detect_lp else 0.0
    v[S_BP] = 1.0 if s.detect_bp else 0.0
    v[S_HB] = 1.0 if s.detect_hopf else 0.0
    v[S_LOCTOL] = s.locate_tol
    v[S_WEIGHT] = s.param_weight
    v[S_DIR] = 1.0 if s.direction >= 0 else -1.0
    return v


_KIND = {1: SpecialKind.LP, 2: SpecialKind.BP, 3: SpecialKind.HB, 4: SpecialKind.NS}
