"""Domains of attraction (krit_cli.numerics.basins.domains) against closed-form basins.

* Bistable x' = x - x^3, y' = -y: stable equilibria (+-1, 0), saddle at the origin; the basins
  are x > 0 and x < 0 exactly (the line x = 0 is the saddle's stable manifold). Lyapunov
  function of A = diag(-2, -1): P = diag(1/4, 1/2), dV/dt = -d1^2 (1 + d1)(2 + d1)/2 - d2^2,
  first zero on the ellipsoid family at d = (-1, 0): c* = V(-1, 0) = 1/4 exactly.
* Polar system r' = -a r (r^2 - 1)(r^2 - 4), theta' = 1 (x' = x h - y, y' = y h + x with
  h = -a (r^2 - 1)(r^2 - 4)): stable focus at 0, unstable cycle r = 1, stable cycle r = 2 of
  period 2 pi with the nontrivial multiplier exp(T dr'/dr|_{r=2}) = exp(-24 a 2 pi) (the
  radial equation decouples). Basin boundary: the circle r = 1. A = [[-4a, -1], [1, -4a]] gives
  P = I / (8a), dV/dt = r^2 h(r^2) / (4a): c* = V(r = 1) = 1 / (8a).
* x' = x^2 - x, y' = -y: x0 < 1 -> 0, x0 > 1 blows up in finite time (diverged), x0 = 1 is an
  (unstable) equilibrium: unresolved.
* Van der Pol (mu = 1): period 6.663286859323130 (published, e.g. Strogatz / high-precision
  computations); for a planar system the nontrivial multiplier is exp(int_0^T div f dt)
  (Liouville), div f = mu (1 - x^2): a second, independent computation of the multiplier.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from numba import njit

from krit_cli.numerics.basins import domains as B
from krit_cli.numerics.trajectories import integrate as it
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions


@njit(RHS_SIG, cache=True)
def _bistable(x, p, out):
    out[0] = x[0] - x[0] ** 3
    out[1] = -x[1]


@njit(RHS_SIG, cache=True)
def _polar(x, p, out):
    s = x[0] * x[0] + x[1] * x[1]
    h = -p[0] * (s - 1.0) * (s - 4.0)
    out[0] = x[0] * h - x[1]
    out[1] = x[1] * h + x[0]


@njit(RHS_SIG, cache=True)
def _blowup(x, p, out):
    out[0] = x[0] * x[0] - x[0]
    out[1] = -x[1]


@njit(RHS_SIG, cache=True)
def _vdp(x, p, out):
    out[0] = x[1]
    out[1] = p[0] * (1.0 - x[0] * x[0]) * x[1] - x[0]


BIST = ModelFunctions(_bistable, missing_jacobian, False)
POLAR = ModelFunctions(_polar, missing_jacobian, False)
BLOWUP = ModelFunctions(_blowup, missing_jacobian, False)
VDP = ModelFunctions(_vdp, missing_jacobian, False)
IG = B.IntegrationSettings()
PLANE = B.SectionPlane.axes([0.0, 0.0], 0, 1)


# ------------------------------------------------------------------------------- section plane
def test_section_plane_axes_and_directions():
    pl = B.SectionPlane.axes([5.0, 7.0, 3.0], 0, 2)
    u, v, X = pl.grid([-1.0, 1.0], [0.0, 2.0], 3, 5)
    assert X.shape == (15, 3)
    # node k = j*n1 + i at (u_i, v_j); the other state stays at the centre's value
    assert np.allclose(X[1 * 3 + 2], [1.0, 7.0, 0.5])
    assert np.all(X[:, 1] == 7.0)
    pd = B.SectionPlane.from_directions([1.0, 2.0, 3.0], [1.0, 1.0, 0.0], [1.0, 0.0, 1.0])
    assert abs(pd.e1 @ pd.e2) < 1e-15 and abs(np.linalg.norm(pd.e1) - 1) < 1e-15
    uu, vv = pd.project(pd.point(0.3, -0.7))
    assert abs(uu - 0.3) < 1e-14 and abs(vv + 0.7) < 1e-14
    with pytest.raises(ValueError, match="parallel"):
        B.SectionPlane.from_directions([0, 0, 0], [1, 1, 0], [2, 2, 0])


# ------------------------------------------------------------------------------- Lyapunov ellipsoids
def test_lyapunov_level_bistable_closed_form():
    """Q = I: P = diag(1/4, 1/2), c* = 1/4. Modal (the default's second candidate): T = I, P = I,
    dV/dt = -2 d1^2 (1 + d1)(2 + d1) - 2 d2^2, first zero at d = (-1, 0): c* = 1, an ellipsoid of
    larger volume (c / sqrt(det P) = 1 against 0.25 sqrt(8) = 0.71), so the default takes it."""
    att, msg = B.equilibrium_attractor(BIST, [0.9, 0.1], np.zeros(1), r_max=3.0)
    assert msg == "" and np.allclose(att.x, [1.0, 0.0], atol=1e-12)
    assert np.allclose(att.P, np.eye(2), atol=1e-12)
    assert att.level_unsafe == pytest.approx(1.0, rel=1e-7)  # c* = V(-1, 0)
    assert att.level == pytest.approx(0.5, rel=1e-7)  # safety 0.5
    P, c, c_star, _, _ = B.lyapunov_ellipsoid(BIST, att.x, np.zeros(1), r_max=3.0, Q=np.eye(2))
    assert np.allclose(P, np.diag([0.25, 0.5]), atol=1e-12)
    assert c_star == pytest.approx(0.25, rel=1e-7)
    assert c == pytest.approx(0.125, rel=1e-7)


@pytest.mark.parametrize("a", [0.25, 0.02])
def test_lyapunov_level_polar_closed_form(a):
    att, _ = B.equilibrium_attractor(POLAR, [0.05, -0.02], np.array([a]), r_max=3.0)
    assert np.allclose(att.P, np.eye(2) / (8 * a), rtol=1e-10)
    assert att.level_unsafe == pytest.approx(1.0 / (8 * a), rel=1e-7)


@pytest.mark.parametrize("funcs,p,guess", [(POLAR, [0.25], [0.0, 0.0]), (BIST, [0.0], [-1.0, 0.0])])
def test_lyapunov_ellipsoid_inside_basin(funcs, p, guess):
    """Random points inside the ellipsoid, integrated without stops, all converge to x_e."""
    p = np.array(p)
    att, _ = B.equilibrium_attractor(funcs, guess, p, r_max=3.0)
    rng = np.random.default_rng(1)
    L = np.linalg.cholesky(np.linalg.inv(att.P / att.level))  # ellipsoid = L (unit ball)
    g = rng.standard_normal((300, 2))
    g *= (rng.uniform(0, 1, 300) ** 0.5 / np.linalg.norm(g, axis=1))[:, None]
    g[:40] *= 0.999 / np.linalg.norm(g[:40], axis=1)[:, None]  # on the boundary too
    X = att.x + g @ L.T
    assert np.all(att.contains(X))
    ens = it.integrate_ensemble(funcs, X, p, 60.0)
    assert np.all(ens.status == it.T_END)
    assert np.max(np.abs(ens.x - att.x)) < 1e-6


def test_unstable_equilibrium_refused():
    att, msg = B.equilibrium_attractor(BIST, [0.01, 0.0], np.zeros(1), r_max=1.0)
    assert att is None and "unstable" in msg


# ------------------------------------------------------------------------------- closed orbits
@pytest.mark.parametrize("a", [0.25, 0.02, 0.0005])
def test_orbit_period_and_multiplier_polar(a):
    p = np.array([a])
    orb, msg = B.orbit_attractor(POLAR, [1.7, 0.4], 6.0, p, IG, settle_periods=5)
    assert msg == "" and orb.stable
    assert abs(orb.period - 2 * math.pi) < 1e-6
    assert abs(np.hypot(*orb.point) - 2.0) < 1e-7
    assert abs(np.max(np.hypot(orb.profile[:, 0], orb.profile[:, 1])) - 2.0) < 1e-7
    mu_exact = math.exp(-24 * a * 2 * math.pi)  # 4e-17, 0.049, 0.93 (weakly contracting: q_eff = 0.96)
    assert abs(abs(orb.multipliers[0]) - mu_exact) < max(1e-6 * mu_exact, 1e-8)
    # the disc stays off the unstable cycle r = 1 (inner edge > 1) and inside r < 3
    assert 0 < orb.radius < 1.0


def test_van_der_pol_period_and_liouville_multiplier():
    p = np.array([1.0])
    orb, msg = B.orbit_attractor(VDP, [2.0, 0.0], 6.6, p, IG, settle_periods=10)
    assert msg == ""
    assert abs(orb.period - 6.663286859323130) < 1e-7
    # Liouville: mu = exp(int div f dt); trapezoid on a uniform periodic grid is spectrally accurate
    x = orb.profile[:-1, 0]
    div = p[0] * (1.0 - x**2)
    mu_liouville = math.exp(np.mean(div) * orb.period)
    assert abs(orb.multipliers[0].real - mu_liouville) < 1e-5 * mu_liouville + 1e-9


def test_same_cycle_from_two_starts_is_one_cycle():
    p = np.array([0.25])
    o1, _ = B.orbit_attractor(POLAR, [2.0, 0.0], 6.3, p, IG)
    o2, _ = B.orbit_attractor(POLAR, [-0.3, -2.5], 6.3, p, IG, settle_periods=3)
    assert np.linalg.norm(o1.point - o2.point) > 1.0  # different section points ...
    ds = B.DiscoverySettings()
    assert B.same_orbit(o1, o2, ds) and B.same_orbit(o2, o1, ds)  # ... one cycle
    # the Hopf-like cycle of another size is not the same cycle
    o3, _ = B.orbit_attractor(VDP, [2.0, 0.0], 6.6, np.array([1.0]), IG, settle_periods=10)
    assert not B.same_orbit(o1, o3, ds)


# ------------------------------------------------------------------------------- basin maps
def test_bistable_basin_map_closed_form():
    p = np.zeros(1)
    eqs = [B.equilibrium_attractor(BIST, g, p, r_max=3.0)[0] for g in ([-1.0, 0.0], [1.0, 0.0])]
    bm = B.basin_map(BIST, p, PLANE, [-2.0, 2.0], [-2.0, 2.0], 21, 21, eqs, t_max=100.0)
    U, _ = np.meshgrid(bm.u, bm.v)
    cell = bm.u[1] - bm.u[0]
    far = np.abs(U) > cell
    expected = np.where(U < 0, 0, 1)
    assert np.array_equal(bm.labels[far], expected[far])
    # the column x = 0 is the saddle's stable manifold: honestly unresolved
    assert np.all(bm.labels[np.abs(U) < 1e-12] == B.UNRESOLVED)
    assert bm.counts() == {B.UNRESOLVED: 21, 0: 210, 1: 210}
    assert bm.fraction(0) == pytest.approx(210 / 441)
    assert np.all(bm.t_end[bm.labels >= 0] < 100.0)


@pytest.mark.parametrize("a", [0.25, 0.02])
def test_polar_discovery_and_map_closed_form(a):
    p = np.array([a])
    _, _, Xs = PLANE.grid([-3, 3], [-3, 3], 7, 7)
    d = B.discover_attractors(POLAR, p, Xs, equilibrium_seeds=[[0.3, 0.2]], r_max=3.0, ig=IG)
    kinds = [x.kind for x in d.attractors]
    assert kinds == ["equilibrium", "orbit"], (kinds, d.notes)  # the cycle is found once, not twice
    eq, orb = d.attractors
    assert np.max(np.abs(eq.x)) < 1e-12
    assert abs(orb.period - 2 * math.pi) < 1e-6
    assert abs(np.hypot(*orb.point) - 2.0) < 1e-7
    bm = B.basin_map(POLAR, p, PLANE, [-3, 3], [-3, 3], 21, 21, d.attractors, t_max=500.0)
    U, V = np.meshgrid(bm.u, bm.v)
    R = np.hypot(U, V)
    cell = bm.u[1] - bm.u[0]
    far = np.abs(R - 1.0) > cell
    assert np.array_equal(bm.labels[far], np.where(R < 1, 0, 1)[far])
    assert np.all(bm.labels >= 0)  # no grid node lies on r = 1 exactly


def test_rediscovery_with_known_cycle_adds_nothing():
    p = np.array([0.25])
    orb, _ = B.orbit_attractor(POLAR, [2.0, 0.0], 6.3, p, IG)
    eq, _ = B.equilibrium_attractor(POLAR, [0.0, 0.0], p, r_max=3.0)
    _, _, Xs = PLANE.grid([-3, 3], [-3, 3], 5, 5)
    d = B.discover_attractors(POLAR, p, Xs, known=[orb, eq], r_max=3.0, ig=IG)
    assert [x.kind for x in d.attractors] == ["equilibrium", "orbit"] and d.attractors[1] is orb
    assert d.examined == 0  # every sample entered a known neighbourhood


def test_diverged_unresolved_and_failed_labels():
    p = np.zeros(1)
    eq, _ = B.equilibrium_attractor(BLOWUP, [0.1, 0.0], p, r_max=1.0)
    bm = B.basin_map(BLOWUP, p, PLANE, [-1.0, 3.0], [-1.0, 1.0], 21, 5, [eq], t_max=50.0)
    U, _ = np.meshgrid(bm.u, bm.v)
    assert np.all(bm.labels[U < 1.0 - 1e-9] == 0)
    assert np.all(bm.labels[U > 1.0 + 1e-9] == B.DIVERGED)  # finite-time blow-up beyond x = 1
    on = np.abs(U - 1.0) < 1e-12
    assert on.sum() == 5 and np.all(bm.labels[on] == B.UNRESOLVED)  # the unstable equilibrium x = 1
    # blow-up time of x' = x^2 - x from x0 > 1: t* = ln(x0 / (x0 - 1)); the bound 1e8 is reached just before
    x0 = bm.u[bm.u > 1.0 + 1e-9]
    t_star = np.log(x0 / (x0 - 1.0))
    assert np.all(np.abs(bm.t_end[0, bm.u > 1.0 + 1e-9] - t_star) < 1e-6)
    # a step budget of 3 fails every node that does not start inside the ellipsoid
    ig = B.IntegrationSettings(max_steps=3)
    bm2 = B.basin_map(BLOWUP, p, PLANE, [-1.0, 3.0], [-1.0, 1.0], 21, 5, [eq], t_max=50.0, ig=ig)
    inside = eq.contains(PLANE.grid([-1.0, 3.0], [-1.0, 1.0], 21, 5)[2]).reshape(5, 21)
    assert np.all(bm2.labels[~inside & (U < 0.9)] == B.FAILED)
    assert np.all(bm2.labels[inside] == 0)


def test_numba_cache_hit_in_a_second_process():
    code = ("import numpy as np\n"
            "from krit_cli.numerics.basins import domains as B\n"
            "from krit_cli.numerics.core.derivatives import missing_jacobian\n"
            "from krit_cli.models import get_model\n"
            "m = get_model('pitchfork')\n"
            "B.equilibrium_attractor(m.funcs, [1.0, 0.0], np.array([1.0]), r_max=1.0)\n"
            "d = B.lyapunov_violation_level\n"
            "print(sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values()))\n")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    assert int(out[0]) >= 1 and int(out[1]) == 0


def test_lorenz_equilibria_and_symmetric_map():
    """Lorenz r = 20: C+- = (+-sqrt(b (r - 1)), +-sqrt(b (r - 1)), r - 1) found by discovery; the
    system is symmetric under (x, y, z) -> (-x, -y, z), so on a symmetric grid the map is
    antisymmetric (label C+ <-> C-) except where chaotic transients make single nodes sensitive."""
    from krit_cli.models import get_model

    m = get_model("lorenz")
    p = m.param_vector({"r": 20.0})
    pl = B.SectionPlane.axes([0.0, 0.0, 19.0], 0, 1)
    _, _, Xs = pl.grid([-20, 20], [-25, 25], 4, 4)
    d = B.discover_attractors(m.funcs, p, Xs, r_max=10.0, ig=IG, ds=B.DiscoverySettings(t_transient=100, t_window=20))
    assert [a.kind for a in d.attractors] == ["equilibrium", "equilibrium"], d.notes
    c = math.sqrt(8.0 / 3.0 * 19.0)
    got = sorted(tuple(np.round(a.x, 9)) for a in d.attractors)
    assert np.allclose(got, [(-c, -c, 19.0), (c, c, 19.0)], atol=1e-9)
    bm = B.basin_map(m.funcs, p, pl, [-20, 20], [-25, 25], 21, 21, d.attractors, t_max=400.0)
    # the centre node (0, 0, 19) is on the z axis, the stable manifold of the saddle at the origin
    assert bm.labels[10, 10] == B.UNRESOLVED
    others = np.ones_like(bm.labels, dtype=bool)
    others[10, 10] = False
    assert np.all(bm.labels[others] >= 0)
    flipped = bm.labels[::-1, ::-1]
    agree = np.mean((bm.labels == 1 - flipped)[others])
    assert agree >= 0.95, agree
    # the node nearest each equilibrium belongs to it
    for k, a in enumerate(d.attractors):
        i = np.argmin(np.abs(bm.u - a.x[0]))
        j = np.argmin(np.abs(bm.v - a.x[1]))
        assert bm.labels[j, i] == k
