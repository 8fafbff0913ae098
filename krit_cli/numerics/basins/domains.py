"""Compatibility module: the basin numerics by concept live in :mod:`.sections` (plane, grid,
labels), :mod:`.neighbourhoods` (Lyapunov ellipsoids, Poincare discs), :mod:`.maps` (stop set,
basin map) and :mod:`.discovery` (attractors found from the nodes). Everything is re-exported."""

from .discovery import *  # noqa: F401,F403
from .discovery import AperiodicAttractor, classify_unsettled, discover_and_map, largest_lyapunov  # noqa: F401
from .neighbourhoods import _polyline_distance  # noqa: F401
from .maps import *  # noqa: F401,F403
from .neighbourhoods import *  # noqa: F401,F403
from .neighbourhoods import _jacobian, _plane_basis, _rhs, _sample_directions, _unit_normal  # noqa: F401
from .sections import *  # noqa: F401,F403
