"""Continuation of periodic orbits by orthogonal collocation with condensation of parameters.

Discretisation (de Boor & Swartz, SIAM J. Numer. Anal. 10, 1973; AUTO: Doedel, Keller &
Kernevez, IJBC 1, 1991). Time is scaled to [0, 1], x' = T f(x, p). The mesh
0 = t_0 < ... < t_N = 1 has N (NTST) intervals; on interval j the solution is the degree-m
(m = NCOL) polynomial through m + 1 equally spaced nodes, the last node of interval j being
the first of interval j + 1 (continuity). Unknowns: the N m + 1 node values (N m + 1, n),
the period T and the parameter p. Equations:

* collocation at the m Gauss-Legendre points of every interval, sum_i l_i'(z) x_i / h_j
  - T f(x(z), p) = 0;
* periodicity x(1) - x(0) = 0;
* integral phase condition int_0^1 <x(t), x_prev'(t)> dt = 0 against the previous orbit;
* pseudo-arclength int_0^1 <x - x_0, x_0'> dt + (p - p_0) p_0' - ds = 0 (T is not in the
  arclength norm, as in AUTO).

Linear solves (each Newton iteration, with the tangent as a second right-hand side):

1. per interval, Gaussian elimination with partial pivoting of the m - 1 interior node
   blocks (condensation of parameters), also applied to the two bordering rows;
2. a stable sweep over the reduced almost-block-diagonal system A_j X_j + B_j X_{j+1} +
   C_j (T, p) = r_j that eliminates X_1 .. X_{N-1} pairwise with row pivoting (AUTO's
   REDUCE), leaving rows P_0 X_0 + P_N X_N + ... ;
3. a dense (2n + 2) system in X_0, X_N, T, p; back-substitution.

Cost is linear in N. The rows P_0 X_0 + P_N X_N = 0 left by the sweep give the monodromy
matrix M = -P_N^{-1} P_0 of the collocation system (Fairgrieve & Jepson, SIAM J. Numer.
Anal. 28, 1991), whose eigenvalues are the Floquet multipliers.

Mesh adaptation equidistributes |x^(m+1)|^(1/(m+1)) estimated from the jumps of the
piecewise-constant x^(m) (Russell & Christiansen, SIAM J. Numer. Anal. 15, 1978).

The package is split by concept (as BifurcationKit's ``periodicorbit/`` and its ``MeshCollocationCache``):
:mod:`.common` (codes, layouts), :mod:`.tables` (Gauss points, Lagrange bases), :mod:`.assemble` (the system
and its Jacobian), :mod:`.condense` (condensation of parameters and the reduced solve), :mod:`.corrector`
(Newton and chord Newton), :mod:`.mesh` (adaptation), :mod:`.kernel` (the continuation loop),
:mod:`.profiles` (evaluation of stored orbits), :mod:`.entries` (entry points for benchmarks and tests).
Every public name stays importable from ``krit_cli.numerics.orbits.collocation``."""

from ...core import jitcache  # noqa: F401  (tree-stamped numba cache, before any cached definition)
from .common import (  # noqa: F401
    CHORD_FINISH,
    F64_3D,
    FWD_STEP,
    I_HOMKIND,
    I_NADAPT,
    I_NCHORD,
    I_NEWTON_START,
    I_NFACT,
    I_NFAIL,
    I_NJUMP,
    I_NPTS,
    I_NSP,
    I_NUNLAB,
    I_STATUS,
    NRHS,
    N_INFO,
    N_SETTINGS,
    SP_BPC,
    SP_LPC,
    SP_NS,
    SP_PD,
    ST_HOMOCLINIC,
    ST_MAX_POINTS,
    ST_NONFINITE,
    ST_RANGE,
    ST_SHRANK,
    ST_START_FAILED,
    ST_STEP_TOO_SMALL,
    S_ADAPT,
    S_AMP_MIN,
    S_CHORD,
    S_CHORD_TARGET,
    S_DET_BPC,
    S_DET_LPC,
    S_DET_NS,
    S_DET_PD,
    S_DS,
    S_DS_MAX,
    S_DS_MIN,
    S_FACT_COST,
    S_FAST_IT,
    S_FLQ_TOL,
    S_GROWTH,
    S_HOM_WIN,
    S_LAG,
    S_LOC_MAXIT,
    S_LOC_TOL,
    S_MAXIT,
    S_MAXP,
    S_PMAX,
    S_PMIN,
    S_PWEIGHT,
    S_JUMP,
    S_QUAD,
    S_RETRY,
    S_TMAX,
    S_TOL,
)
from .tables import (  # noqa: F401
    _collocation_matrices,
    _collocation_matrices_cached,
    _lagrange_into,
    collocation_matrices,
    lagrange_eval,
    node_times,
)
from .assemble import (  # noqa: F401
    _l2dot,
    alloc_workspace,
    assemble,
    border_rows,
    residual,
)
from .condense import (  # noqa: F401
    _back_substitute,
    _border_interior,
    _border_sweep,
    _eliminate,
    _final_system,
    _replay,
    condense_interior,
    condensed_solve,
    reborder,
    reduced_solve,
)
from .corrector import (  # noqa: F401
    _apply_update,
    _newton_equivalent,
    _unit_tangent,
    chord_solve,
    correct,
    correct_step,
)
from .mesh import (  # noqa: F401
    _remesh,
    adapted_mesh,
    interpolate_profile,
)
from .kernel import (  # noqa: F401
    _amplitude,
    _locate,
    _test_value,
    continue_kernel,
)
from .profiles import (  # noqa: F401
    _eval_near,
    _eval_point,
    branch_profiles,
    profile_extrema,
)
from .entries import (  # noqa: F401
    chord_entry,
    reborder_entry,
    system_entry,
    timing_entry,
)
