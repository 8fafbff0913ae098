"""Numba kernels of the trajectory integrator (see :mod:`krit_cli.numerics.trajectories.integrate`).

* ``dopri5``: explicit Dormand-Prince 5(4), FSAL, with the 4th-order continuous
  extension (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., sec. II.4-II.6,
  the coefficients of their code DOPRI5), step control with safety 0.9 and the
  PI (Lund-stabilised) controller of DOPRI5 (beta = 0.04).
* ``rodas4``: the L-stable, stiffly accurate Rosenbrock method RODAS4 of order 4 with an
  embedded order-3 estimate (Hairer & Wanner, *Solving ODEs II*, 2nd ed., sec. IV.7,
  the coefficients of Hairer's code RODAS, in the transformed variables u_i);
  autonomous form (the models are f(x, p)); dense output by cubic Hermite interpolation
  (order 3) from (x0, f0, x1, f1), f1 being the next step's first stage anyway.

Everything a trajectory can do is in :func:`solve_core`: output at requested times,
secant-plane crossings (located on the dense output by the Illinois method), a
user region function g(x, p) < 0, attractor neighbourhoods (ellipsoids checked at step
ends, secant-plane discs checked at located crossings), divergence and limits.

This module re-exports the split kernels (one file per method, as scipy's ``integrate/_ivp``):
:mod:`.common` (status codes, layouts, error norm, starting step), :mod:`.dopri5`, :mod:`.rodas4`,
:mod:`.events`, :mod:`.kernel` (``solve_core`` over the records TrajStart, TrajOptions, Stops, TrajOut,
split into named steps, and the entry points)."""

from .common import (  # noqa: F401
    DIVERGED,
    ENSEMBLE_SIG,
    ENTERED,
    EVENT,
    F64_3D,
    FO_ATOL,
    FO_BETA,
    FO_BOUND,
    FO_H0,
    FO_HMAX,
    FO_LEN,
    FO_RTOL,
    IO_FIXED,
    IO_LEN,
    IO_MAX_STEPS,
    IO_METHOD,
    IO_SEC_HITS,
    IO_STORE_STEPS,
    IO_USE_REGION,
    MAX_STEPS,
    METHOD_DOPRI5,
    METHOD_RODAS4,
    NONFINITE,
    REGION_SIG,
    REGION_TYPE,
    SINGLE_SIG,
    STEP_TOO_SMALL,
    ST_LEN,
    ST_NEV,
    ST_NEV_ALL,
    ST_NJAC,
    ST_NOUT,
    ST_NREJ,
    ST_NRHS,
    ST_NSTEPS,
    T_END,
    _COMMON_ARGS,
    _EPS,
    _err_norm,
    _initial_step,
    dense_eval,
    no_region,
)
from .dopri5 import (  # noqa: F401
    A21,
    A31,
    A32,
    A41,
    A42,
    A43,
    A51,
    A52,
    A53,
    A54,
    A61,
    A62,
    A63,
    A64,
    A65,
    A71,
    A73,
    A74,
    A75,
    A76,
    D1,
    D3,
    D4,
    D5,
    D6,
    D7,
    E1,
    E3,
    E4,
    E5,
    E6,
    E7,
    _dopri5_dense,
    _dopri5_step,
)
from .rodas4 import (  # noqa: F401
    ROS_A,
    ROS_C,
    ROS_GAMMA,
    _hermite_dense,
    _rodas4_step,
)
from .events import (  # noqa: F401
    _bad_state,
    _crossed,
    _in_ellipsoid,
    _locate_on_dense,
    _plane_value,
    _which_ellipsoid,
)
from .kernel import (  # noqa: F401
    EventWork,
    StepWork,
    Stops,
    TrajOptions,
    TrajOut,
    TrajStart,
    solve_core,
    solve_ensemble_entry,
    solve_single_entry,
)
