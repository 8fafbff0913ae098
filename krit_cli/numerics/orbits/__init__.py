"""Periodic orbits: orthogonal collocation with condensation of parameters, pseudo-arclength
continuation of families from Hopf points, Floquet multipliers, LPC / PD / NS / BPC points,
and multiple shooting as the second method."""

from .._lazy import lazy_exports

_EXPORTS = {
    "OrbitSettings": ".families",
    "OrbitStatus": ".families",
    "OrbitSpecialKind": ".families",
    "OrbitStart": ".families",
    "Orbit": ".families",
    "OrbitBranch": ".families",
    "OrbitSpecialPoint": ".families",
    "orbit_from_hopf": ".families",
    "orbit_from_hopf_auto": ".families",
    "orbit_from_special_point": ".families",
    "orbit_from_simulation": ".families",
    "continue_orbits": ".families",
    "switch_at_pd": ".families",
    "orbit_profile": ".families",
    "shoot_orbit": ".families",
    "multipliers_of": ".floquet",
    "is_stable": ".floquet",
    "n_unstable": ".floquet",
    "flow_samples": ".shooting",
    "variational_samples": ".shooting",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
