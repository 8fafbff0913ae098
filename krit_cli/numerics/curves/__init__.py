"""Codimension-2 curves in two parameters: folds and Hopf points of equilibria continued by
minimally augmented systems, with CP / BT / ZH / GH / HH points on them; folds of cycles (LPC, with
CPC points) on the collocation discretisation (cycles); period doubling (PD) and Neimark-Sacker (NS)
curves of cycles (cycle_bifs)."""

from .._lazy import lazy_exports

_EXPORTS = {
    "CurveSettings": ".continuation",
    "Curve": ".continuation",
    "CurveSpecialPoint": ".continuation",
    "CurveSpecialKind": ".continuation",
    "continue_fold_curve": ".continuation",
    "continue_hopf_curve": ".continuation",
    "LPCSettings": ".cycles",
    "LPCCurve": ".cycles",
    "continue_lpc_curve": ".cycles",
    "correct_lpc_point": ".cycles",
    "CycleBifSettings": ".cycle_bifs",
    "CycleBifCurve": ".cycle_bifs",
    "continue_cycle_bif_curve": ".cycle_bifs",
    "correct_cycle_bif_point": ".cycle_bifs",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
