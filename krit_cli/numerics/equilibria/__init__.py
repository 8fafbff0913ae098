"""Equilibria in one parameter: pseudo-arclength continuation with a Moore-Penrose
corrector, LP / BP / Hopf test functions and their location, branch switching, surface-limit
points, and the systematic search for every equilibrium in a box."""

from .._lazy import lazy_exports

_EXPORTS = {
    "continue_equilibrium": ".driver",
    "continue_with_branch_switching": ".switching",
    "locate_special": ".driver",
    "branch_directions": ".switching",
    "hopf_test": ".detect",
    "extended_newton": ".detect",
    "lyapunov_coefficient": ".detect",
    "first_lyapunov": ".detect",
    "LimitCrossing": ".limits",
    "branch_margins": ".limits",
    "find_limit_crossings": ".limits",
    "SearchResult": ".search",
    "search_equilibria": ".search",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
