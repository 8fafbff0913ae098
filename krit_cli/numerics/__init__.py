"""krit numerics, free of I/O, by capability (docs/architecture.md).

  core/          signatures, linear algebra, derivatives, Newton, stability classes, results
  equilibria/    one-parameter continuation, LP/BP/Hopf detection, limits, search
  curves/        fold and Hopf curves in two parameters
  orbits/        collocation, families of periodic orbits, Floquet, shooting
  trajectories/  DOPRI5 / RODAS4 with events and ensembles
  basins/        domains of attraction on plane sections

The entry points that runners call are re-exported here, lazily: importing this package loads
no numba code until a name is used."""

from ._lazy import lazy_exports

_EXPORTS = {
    "ModelFunctions": ".core",
    "missing_jacobian": ".core",
    "jacobian_entry": ".core",
    "newton_equilibrium": ".core",
    "classify": ".core",
    "Stability": ".core",
    "SpecialKind": ".core",
    "BranchStatus": ".core",
    "ContinuationSettings": ".core",
    "SpecialPoint": ".core",
    "Branch": ".core",
    "continue_equilibrium": ".equilibria",
    "continue_with_branch_switching": ".equilibria",
    "locate_special": ".equilibria",
    "branch_directions": ".equilibria",
    "hopf_test": ".equilibria",
    "extended_newton": ".equilibria",
    "lyapunov_coefficient": ".equilibria",
    "first_lyapunov": ".equilibria",
    "LimitCrossing": ".equilibria",
    "branch_margins": ".equilibria",
    "find_limit_crossings": ".equilibria",
    "SearchResult": ".equilibria",
    "search_equilibria": ".equilibria",
    "CurveSettings": ".curves",
    "Curve": ".curves",
    "CurveSpecialPoint": ".curves",
    "CurveSpecialKind": ".curves",
    "continue_fold_curve": ".curves",
    "continue_hopf_curve": ".curves",
    "OrbitSettings": ".orbits",
    "OrbitStatus": ".orbits",
    "OrbitSpecialKind": ".orbits",
    "OrbitStart": ".orbits",
    "Orbit": ".orbits",
    "OrbitBranch": ".orbits",
    "OrbitSpecialPoint": ".orbits",
    "orbit_from_hopf": ".orbits",
    "orbit_from_hopf_auto": ".orbits",
    "orbit_from_special_point": ".orbits",
    "orbit_from_simulation": ".orbits",
    "continue_orbits": ".orbits",
    "switch_at_pd": ".orbits",
    "orbit_profile": ".orbits",
    "shoot_orbit": ".orbits",
    "multipliers_of": ".orbits",
    "is_stable": ".orbits",
    "n_unstable": ".orbits",
    "flow_samples": ".orbits",
    "variational_samples": ".orbits",
    "integrate": ".trajectories",
    "integrate_ensemble": ".trajectories",
    "Trajectory": ".trajectories",
    "EnsembleResult": ".trajectories",
    "PlaneEvent": ".trajectories",
    "RegionEvent": ".trajectories",
    "EllipsoidStop": ".trajectories",
    "SecantStop": ".trajectories",
    "StopSet": ".trajectories",
    "status_message": ".trajectories",
    "SectionPlane": ".basins",
    "EquilibriumAttractor": ".basins",
    "OrbitAttractor": ".basins",
    "IntegrationSettings": ".basins",
    "BasinMap": ".basins",
    "basin_map": ".basins",
    "equilibrium_attractor": ".basins",
    "orbit_attractor": ".basins",
    "DiscoverySettings": ".basins",
    "Discovery": ".basins",
    "discover_attractors": ".basins",
    "labels_from_ensemble": ".basins",
}
__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
