"""Trajectories: Dormand-Prince 5(4) with dense output and RODAS4 for stiff models, events
(planes, regions) located on the dense output, stop sets, and ensembles over numba threads."""

from .._lazy import lazy_exports

_EXPORTS = {
    "integrate": ".integrate",
    "integrate_ensemble": ".integrate",
    "Trajectory": ".integrate",
    "EnsembleResult": ".integrate",
    "PlaneEvent": ".integrate",
    "RegionEvent": ".integrate",
    "EllipsoidStop": ".integrate",
    "SecantStop": ".integrate",
    "StopSet": ".integrate",
    "status_message": ".integrate",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
