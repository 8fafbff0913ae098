"""Recovery control by descent along the equilibrium manifold (Goman & Khramtsovsky 1998,
section 5, eqs. 5.1-5.3): the objective W (``objective``), the reduced gradient and the
projected descent with fold location (``descent``, ``fold``), and the dynamic jump to a
guaranteed neighbourhood of a stable equilibrium (``jump``)."""

from .._lazy import lazy_exports

_EXPORTS = {
    "ObjectiveError": ".objective",
    "compile_objective": ".objective",
    "energy_expression": ".objective",
    "expression_names": ".objective",
    "DescentSettings": ".descent",
    "RecoveryPath": ".descent",
    "PathPoint": ".descent",
    "JumpRecord": ".descent",
    "descend": ".descent",
    "reduced_gradient": ".descent",
    "locate_fold": ".fold",
    "JumpSettings": ".jump",
    "JumpResult": ".jump",
    "jump_to_equilibrium": ".jump",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
