"""Gain scheduling by region of two states: polygon regions and traced basin domains
(signed distance, packed for the compiled region event), switched integration with the
switch located at the boundary, hysteresis, chattering statistics, ensembles and a blended rhs."""

from .._lazy import lazy_exports

_EXPORTS = {
    "pack_region": ".regions",
    "with_region": ".regions",
    "region_value": ".regions",
    "signed_distance": ".regions",
    "self_crossing": ".regions",
    "ring_area": ".regions",
    "region_area": ".regions",
    "bounding_box": ".regions",
    "trace_domain": ".regions",
    "simplify_ring": ".regions",
    "simplify_region": ".regions",
    "Schedule": ".switched",
    "ScheduledTrajectory": ".switched",
    "ScheduledEnsemble": ".switched",
    "scheduled_integrate": ".switched",
    "scheduled_ensemble": ".switched",
    "blended_functions": ".switched",
    "CHATTERING": ".switched",
    "INSIDE": ".switched",
    "OUTSIDE": ".switched",
    "status_text": ".switched",
    "ensemble": ".ensemble",
    "EnsembleProblem": ".ensemble",
    "EnsembleOptions": ".ensemble",
    "settled_set": ".settle",
    "SettledSet": ".settle",
    "projection_cap": ".settle",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
