"""Attractors found from the nodes, unaided (krit_cli.numerics.basins.discovery), on systems with
known basins and attractors.

* Polar r' = -r (r - 1)(r - 2), theta' = 1 (x' = x h - y, y' = y h + x, h = -(r - 1)(r - 2)):
  stable focus at 0 (A = [[-2, -1], [1, -2]]), unstable cycle r = 1, stable cycle r = 2 of
  period 2 pi, nontrivial multiplier exp(2 pi dr'/dr|_{r=2}) = exp(-4 pi). Basin boundary r = 1.
* Bistable with a curved analytic separatrix: xi' = xi - xi^3, eta' = -eta in the coordinates
  x = xi + c eta^2, y = eta, i.e. x' = xi - xi^3 - 2 c y^2, y' = -y with xi = x - c y^2. Stable
  equilibria (+-1, 0), saddle at 0 whose stable manifold xi = 0 is the parabola x = c y^2: nodes
  with x > c y^2 go to (1, 0), x < c y^2 to (-1, 0).
* Attracting 2-torus: two decoupled Hopf normal forms r_k' = r_k (1 - r_k^2) with frequencies 1
  and sqrt(2) (irrational ratio: quasi-periodic motion on r1 = r2 = 1, largest Lyapunov exponent
  0): reported as quasi-periodic, never as a closed orbit; its nodes stay unresolved.
* Lorenz (sigma 10, r 28, b 8/3): chaotic, largest Lyapunov exponent 0.9056 1/s (Sprott,
  "Chaos and time-series analysis", 2003, table A.1): reported as chaotic.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from krit_cli.numerics.basins import discovery as D
from krit_cli.numerics.basins import domains as B
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions

C_PARABOLA = 0.3
SQRT2 = math.sqrt(2.0)


@njit(RHS_SIG, cache=True)
def _polar12(x, p, out):
    r = math.sqrt(x[0] * x[0] + x[1] * x[1])
    h = -(r - 1.0) * (r - 2.0)
    out[0] = x[0] * h - x[1]
    out[1] = x[1] * h + x[0]


@njit(RHS_SIG, cache=True)
def _parabola(x, p, out):
    xi = x[0] - p[0] * x[1] * x[1]
    out[0] = xi - xi ** 3 - 2.0 * p[0] * x[1] * x[1]
    out[1] = -x[1]


@njit(RHS_SIG, cache=True)
def _torus(x, p, out):
    s1 = 1.0 - (x[0] * x[0] + x[1] * x[1])
    s2 = 1.0 - (x[2] * x[2] + x[3] * x[3])
    out[0] = x[0] * s1 - x[1]
    out[1] = x[1] * s1 + x[0]
    out[2] = x[2] * s2 - p[0] * x[3]
    out[3] = x[3] * s2 + p[0] * x[2]


@njit(RHS_SIG, cache=True)
def _lorenz(x, p, out):
    out[0] = 10.0 * (x[1] - x[0])
    out[1] = x[0] * (28.0 - x[2]) - x[1]
    out[2] = x[0] * x[1] - 8.0 / 3.0 * x[2]


POLAR = ModelFunctions(_polar12, missing_jacobian, False)
PARAB = ModelFunctions(_parabola, missing_jacobian, False)
TORUS = ModelFunctions(_torus, missing_jacobian, False)
LORENZ = ModelFunctions(_lorenz, missing_jacobian, False)
IG = B.IntegrationSettings()


def test_polar_unaided_boundary_r_equals_one():
    """No seeds, no list: the focus and the r = 2 cycle are found from the nodes; every node
    farther than one cell diagonal from r = 1 carries the label of its side of r = 1."""
    plane = B.SectionPlane.axes([0.0, 0.0], 0, 1)
    n = 25
    atts, bm, disc = D.discover_and_map(POLAR, np.zeros(1), plane, (-3.0, 3.0), (-3.0, 3.0), n, n, samples=(2, 2),
                                        t_max=60.0, ig=IG, r_max=1.5)
    kinds = sorted(a.kind for a in atts)
    assert kinds == ["equilibrium", "orbit"], disc.notes
    assert not disc.aperiodic
    eq = next(a for a in atts if a.kind == "equilibrium")
    orb = next(a for a in atts if a.kind == "orbit")
    assert np.linalg.norm(eq.x) < 1e-9
    assert abs(orb.period - 2 * math.pi) < 1e-6 * 2 * math.pi
    assert abs(abs(orb.multipliers[0]) - math.exp(-4 * math.pi)) < 1e-3 * math.exp(-4 * math.pi) + 1e-9
    U, V = np.meshgrid(bm.u, bm.v)
    r = np.hypot(U, V)
    cell = math.hypot(bm.u[1] - bm.u[0], bm.v[1] - bm.v[0])
    ie, io = atts.index(eq), atts.index(orb)
    far = np.abs(r - 1.0) > cell
    assert np.all(bm.labels[far & (r < 1)] == ie)
    assert np.all(bm.labels[far & (r > 1)] == io)
    assert np.sum(far & (r < 1)) > 20 and np.sum(far & (r > 1)) > 300
    assert not np.any(bm.labels == B.UNRESOLVED)


def test_parabola_separatrix_bistable_unaided():
    plane = B.SectionPlane.axes([0.0, 0.0], 0, 1)
    p = np.array([C_PARABOLA])
    atts, bm, disc = D.discover_and_map(PARAB, p, plane, (-2.0, 2.0), (-2.0, 2.0), 21, 21, samples=(3, 3),
                                        t_max=60.0, ig=IG, r_max=1.0)
    assert [a.kind for a in atts] == ["equilibrium", "equilibrium"], disc.notes
    xs = sorted(float(a.x[0]) for a in atts)
    assert abs(xs[0] + 1) < 1e-9 and abs(xs[1] - 1) < 1e-9
    right = next(k for k, a in enumerate(atts) if a.x[0] > 0)
    left = 1 - right
    U, V = np.meshgrid(bm.u, bm.v)
    g = U - C_PARABOLA * V * V  # xi: the separatrix is g = 0
    h = bm.u[1] - bm.u[0]
    # one cell from the parabola: |dg| <= h (1 + 2 c |y| h-slope); 2 h is a safe band
    far = np.abs(g) > 2 * h
    assert np.all(bm.labels[far & (g > 0)] == right)
    assert np.all(bm.labels[far & (g < 0)] == left)
    # unresolved: only nodes on the separatrix to rounding (they tend to the saddle): the saddle
    # (0, 0) itself; (1.2, +-2) are on it up to the rounding of 0.3 * 4, so either side is right
    on = np.abs(g) < 1e-12
    assert np.all(bm.labels[~on] >= 0) and on.sum() == 3
    assert bm.labels[10, 10] == B.UNRESOLVED


def test_torus_reported_quasi_periodic_not_a_cycle():
    plane = B.SectionPlane.axes([0.0, 0.4, 0.0, 0.6], 0, 2)
    ds = B.DiscoverySettings(t_transient=40.0, t_window=60.0, max_candidates=3, t_lyapunov=100.0)
    atts, bm, disc = D.discover_and_map(TORUS, np.array([SQRT2]), plane, (-1.5, 1.5), (-1.5, 1.5), 4, 4,
                                        samples=(2, 2), t_max=40.0, ig=IG, ds=ds, r_max=1.0)
    assert not any(a.kind == "orbit" for a in atts), [a.period for a in atts if a.kind == "orbit"]
    assert len(disc.aperiodic) == 1, disc.notes  # one torus, found once
    tor = disc.aperiodic[0]
    assert tor.type == "quasi-periodic"
    assert abs(tor.lyapunov) < 0.02
    # the motion lies on r1 = r2 = 1
    r1 = np.hypot(tor.profile[:, 0], tor.profile[:, 1])
    r2 = np.hypot(tor.profile[:, 2], tor.profile[:, 3])
    assert np.max(np.abs(r1 - 1)) < 1e-3 and np.max(np.abs(r2 - 1)) < 1e-3
    assert np.all(bm.labels == B.UNRESOLVED)


def test_lorenz_reported_chaotic_with_its_lyapunov_exponent():
    ds = B.DiscoverySettings(t_window=30.0, t_lyapunov=200.0)
    x = np.array([1.0, 1.0, 20.0])
    from krit_cli.numerics.trajectories import integrate as it

    x = it.integrate(LORENZ, x, np.zeros(1), (0.0, 50.0), t_eval=[50.0]).x_final
    att, msg = D.classify_unsettled(LORENZ, x, np.zeros(1), IG, ds, 0.9)
    assert att is not None and att.kind == "aperiodic", msg
    assert att.type == "chaotic"
    assert abs(att.lyapunov - 0.9056) < 0.08  # 200 s of Benettin: a few per cent


def test_refined_polar_map_resolves_r_equals_one_with_few_nodes():
    """Coarse 9 x 9 on [-3, 3]^2, 4 levels (finest lattice 129 x 129, cell 3/64): every integrated
    node farther than one finest cell from r = 1 is right, the filled picture is right farther
    than one coarse cell diagonal, and far fewer nodes are integrated than the 129^2 lattice."""
    from krit_cli.numerics.basins.refine import NOT_INTEGRATED, refined_map

    plane = B.SectionPlane.axes([0.0, 0.0], 0, 1)
    atts, _, _ = D.discover_and_map(POLAR, np.zeros(1), plane, (-3.0, 3.0), (-3.0, 3.0), 5, 5, samples=(2, 2),
                                    t_max=60.0, ig=IG, r_max=1.5)
    ie = next(k for k, a in enumerate(atts) if a.kind == "equilibrium")
    io = 1 - ie
    rm = refined_map(POLAR, np.zeros(1), plane, (-3.0, 3.0), (-3.0, 3.0), 9, 9, 4, atts, t_max=60.0, ig=IG)
    assert rm.labels.shape == (129, 129) and abs(rm.finest_cell[0] - 6.0 / 128) < 1e-15
    U, V = np.meshgrid(rm.u, rm.v)
    r = np.hypot(U, V)
    want = np.where(r < 1.0, ie, io)
    h = math.hypot(*rm.finest_cell)
    integ = rm.integrated
    far = np.abs(r - 1.0) > h
    assert np.all(rm.labels[integ & far] == want[integ & far])
    assert np.all(rm.labels[~integ] == NOT_INTEGRATED)
    # the boundary is resolved: integrated nodes on both sides within two finest cells of r = 1
    near = np.abs(r - 1.0) < 2 * h
    assert np.sum(integ & near & (r < 1)) > 50 and np.sum(integ & near & (r > 1)) > 50
    coarse_diag = math.hypot(6.0 / 8, 6.0 / 8)
    farc = np.abs(r - 1.0) > coarse_diag
    assert np.all(rm.filled[farc] == want[farc])
    assert rm.n_integrated < 0.25 * 129 * 129, rm.n_integrated
    assert sum(rm.nodes_per_level) == rm.n_integrated
