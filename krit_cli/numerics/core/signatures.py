"""Fixed numba signatures of model functions.

A model supplies

* ``rhs(x, p, out)``: writes dx/dt = f(x, p) into ``out`` (all float64, C-contiguous 1-D);
* optionally ``jac(x, p, J)``: writes the state Jacobian df/dx into the C-contiguous
  ``J`` of shape (n, n).

Solvers take them typed as :data:`RHS_TYPE` / :data:`JAC_TYPE` (numba
``FunctionType``): the function is called through a pointer, so a solver is
compiled once for all models and its machine code is cached (``cache=True``).
Solver entry points that Python calls must therefore carry an explicit
signature built from these types; internal helpers may be lazily compiled, as
their arguments are already typed as ``FunctionType``.
"""

from typing import Callable, NamedTuple

from numba import types

from . import jitcache  # noqa: F401  (tree-stamped numba cache, before any cached definition)

F64_1D = types.float64[::1]
F64_2D = types.float64[:, ::1]
C128_1D = types.complex128[::1]
C128_2D = types.complex128[:, ::1]
I64_1D = types.int64[::1]

RHS_SIG = types.void(F64_1D, F64_1D, F64_1D)
JAC_SIG = types.void(F64_1D, F64_1D, F64_2D)

RHS_TYPE = types.FunctionType(RHS_SIG)
JAC_TYPE = types.FunctionType(JAC_SIG)


class ModelFunctions(NamedTuple):
    """What a solver needs of a model: ``rhs``, ``jac`` (or the NaN placeholder) and ``has_jac``.

    Built by :attr:`krit_cli.models.base.Model.funcs`; numerics never import ``models``.
    """

    rhs: Callable
    jac: Callable
    has_jac: bool
