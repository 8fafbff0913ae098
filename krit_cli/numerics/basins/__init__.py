"""Domains of attraction on a plane section: guaranteed neighbourhoods of equilibria (Lyapunov
ellipsoids) and closed orbits (discs on a secant plane), labels from ensembles, discovery of
attractors by recurrence."""

from .._lazy import lazy_exports

_EXPORTS = {
    "SectionPlane": ".domains",
    "EquilibriumAttractor": ".domains",
    "OrbitAttractor": ".domains",
    "IntegrationSettings": ".domains",
    "BasinMap": ".domains",
    "basin_map": ".domains",
    "equilibrium_attractor": ".domains",
    "orbit_attractor": ".domains",
    "DiscoverySettings": ".domains",
    "Discovery": ".domains",
    "discover_attractors": ".domains",
    "discover_and_map": ".domains",
    "resolve_unresolved": ".domains",
    "AperiodicAttractor": ".domains",
    "largest_lyapunov": ".domains",
    "labels_from_ensemble": ".domains",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
