"""Foundations shared by every capability: model-function signatures, linear algebra,
derivatives by differences, Newton on f(x) = 0, stability classes, result containers."""

from .._lazy import lazy_exports

_EXPORTS = {
    "ModelFunctions": ".signatures",
    "RHS_SIG": ".signatures",
    "JAC_SIG": ".signatures",
    "RHS_TYPE": ".signatures",
    "JAC_TYPE": ".signatures",
    "inf_norm": ".linalg",
    "lu_factor": ".linalg",
    "lu_solve": ".linalg",
    "lu_det": ".linalg",
    "solve": ".linalg",
    "det": ".linalg",
    "eigvals_real": ".linalg",
    "missing_jacobian": ".derivatives",
    "jacobian": ".derivatives",
    "jacobian_entry": ".derivatives",
    "param_derivative": ".derivatives",
    "FD_STEP": ".derivatives",
    "NewtonResult": ".newton",
    "newton_equilibrium": ".newton",
    "stability_class": ".stability",
    "default_stability_tol": ".stability",
    "classify": ".stability",
    "Stability": ".results",
    "SpecialKind": ".results",
    "BranchStatus": ".results",
    "ContinuationSettings": ".results",
    "SpecialPoint": ".results",
    "Branch": ".results",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
