"""Gain scheduling numerics against closed forms (planar switched systems).

* event-located switching: drift x1' = 1, x2' = -k x2 switched at x1 = 1 (switch time 1,
  x2 piecewise exponential) and at the tilted line x1 + x2 = c (switch time the root of
  t + x2_0 exp(-k t) = c, found independently by brentq);
* global stability: Hopf normal form r' = r (mu - r^2), theta' = 1, mu = -1 inside a disc S of
  radius R, +1 outside: for R > 1 every start converges (the stable cycle r = 1 lies in S),
  for R < 1 exactly the starts outside S fail (they settle on the cycle, never enter S);
* chattering: x1' = k, k = +1 in S = {x1 < 0}, -1 outside (Filippov sliding on x1 = 0):
  without hysteresis the run chatters; a band h gives switches every h exactly;
* traced domains: every node inside the traced rings has the label, every node outside not.
"""

import math

import numpy as np
import pytest
from numba import njit
from scipy.optimize import brentq

from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions
from krit_cli.numerics.scheduling import regions as R
from krit_cli.numerics.scheduling import switched as S
from krit_cli.numerics.trajectories import integrate as it


@njit(RHS_SIG, cache=True)
def _drift(x, p, out):
    out[0] = 1.0
    out[1] = -p[0] * x[1]


@njit(RHS_SIG, cache=True)
def _hopf(x, p, out):
    r2 = x[0] * x[0] + x[1] * x[1]
    out[0] = p[0] * x[0] - x[1] - x[0] * r2
    out[1] = x[0] + p[0] * x[1] - x[1] * r2


@njit(RHS_SIG, cache=True)
def _slide(x, p, out):
    out[0] = p[0]
    out[1] = -1.0


DRIFT = ModelFunctions(_drift, missing_jacobian, False)
HOPF = ModelFunctions(_hopf, missing_jacobian, False)
SLIDE = ModelFunctions(_slide, missing_jacobian, False)
BOX = np.array([[1.0, -10.0], [20.0, -10.0], [20.0, 10.0], [1.0, 10.0]])


def disc(radius, m=720):
    th = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    return np.column_stack([radius * np.cos(th), radius * np.sin(th)])


# ---- regions ------------------------------------------------------------------------------
def test_signed_distance_square_and_hole():
    sq = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    hole = np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]])
    d = R.signed_distance([sq], np.array([1.0, 3.0, 0.25, 1.0]), np.array([1.0, 1.0, 1.0, 2.5]))
    np.testing.assert_allclose(d, [-1.0, 1.0, -0.25, 0.5], atol=1e-15)
    d2 = R.signed_distance([sq, hole], np.array([1.0, 0.25]), np.array([1.0, 1.0]))
    np.testing.assert_allclose(d2, [0.5, -0.25], atol=1e-15)  # centre of the hole is outside
    assert R.region_area([sq, hole]) == pytest.approx(3.0)


def test_self_crossing_found():
    bow = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    assert R.self_crossing(bow) is not None
    assert R.self_crossing(BOX) is None


def _blob_labels(n1=61, n2=47):
    u = np.linspace(-3.0, 3.0, n1)
    v = np.linspace(-2.0, 2.5, n2)
    U, V = np.meshgrid(u, v)
    inside = ((U / 2.2) ** 2 + (V / 1.6) ** 2 < 1.0) & ~((U - 0.6) ** 2 + V**2 < 0.35)  # ellipse with a hole
    inside |= (np.abs(U + 2.6) < 0.25) & (np.abs(V - 2.0) < 0.3)  # a separate island
    lab = np.where(inside, 0, 1)
    lab[2, 58] = 0  # a single-node island
    return u, v, U, V, lab


def test_traced_domain_matches_labels_exactly():
    u, v, U, V, lab = _blob_labels()
    rings = R.trace_domain(lab, u, v, 0)
    assert len(rings) >= 4  # outer, hole, island, single node
    for r in rings:
        assert R.self_crossing(r) is None
    d = R.signed_distance(rings, U, V)
    np.testing.assert_array_equal(d < 0, lab == 0)


def test_traced_component_and_simplified_within_one_cell():
    u, v, U, V, lab = _blob_labels()
    du, dv = u[1] - u[0], v[1] - v[0]
    seed = (np.argmin(np.abs(v - 0.0)), np.argmin(np.abs(u + 1.5)))
    rings = R.trace_domain(lab, u, v, 0, seed=seed)
    d = R.signed_distance(rings, U, V)
    assert not np.any((d < 0) & (lab != 0))
    assert not (d[2, 58] < 0)  # the island is another component
    simp, kept = R.simplify_region(rings, 0.5 * du, 0.5 * dv)
    assert sum(r.shape[0] for r in simp) < 0.75 * sum(r.shape[0] for r in rings)
    ds = R.signed_distance(simp, U, V)
    # nodes farther than one cell from the traced boundary keep their side
    far = np.abs(d) > math.hypot(du, dv)
    np.testing.assert_array_equal((ds < 0)[far], (d < 0)[far])


def test_traced_basin_map_of_pitchfork():
    from krit_cli.models import get_model
    from krit_cli.numerics.basins import SectionPlane, basin_map, equilibrium_attractor

    model = get_model("pitchfork")
    p = model.param_vector({"mu": 1.0})
    atts = []
    for xg in ([1.0, 0.0], [-1.0, 0.0]):
        a, msg = equilibrium_attractor(model.funcs, np.array(xg), p, r_max=0.5)
        assert a is not None, msg
        atts.append(a)
    plane = SectionPlane.axes(np.zeros(2), 0, 1)
    bm = basin_map(model.funcs, p, plane, (-1.7, 2.3), (-2.0, 2.0), 21, 17, atts, t_max=60.0)
    rings = R.trace_domain(bm.labels, bm.u, bm.v, 0)
    U, V = np.meshgrid(bm.u, bm.v)
    d = R.signed_distance(rings, U, V)
    np.testing.assert_array_equal(d < 0, bm.labels == 0)
    assert np.all((d < 0) == (U > 0))  # the basin of x = +1 is x > 0 (x = 0 is the stable manifold)


# ---- switched integration ---------------------------------------------------------------
def test_switch_located_at_vertical_boundary():
    k_out, k_in, x20 = 0.5, 3.0, 1.0
    sch = S.Schedule(index=0, inside=k_in, outside=k_out, i=0, j=1, rings=[BOX])
    te = np.linspace(0.0, 3.0, 31)
    tr = S.scheduled_integrate(DRIFT, [0.0, x20], [0.0], sch, (0.0, 3.0), t_eval=te, rtol=1e-11, atol=1e-13)
    assert tr.status == it.T_END and tr.n_switches == 1
    assert tr.switch_t[0] == pytest.approx(1.0, abs=1e-10)
    exact = np.where(te <= 1.0, x20 * np.exp(-k_out * te), x20 * np.exp(-k_out) * np.exp(-k_in * (te - 1.0)))
    np.testing.assert_allclose(tr.x[:, 1], exact, rtol=1e-8, atol=1e-12)
    np.testing.assert_array_equal(tr.mode, np.where(te <= 1.0, S.OUTSIDE, S.INSIDE))
    # a switch one step late (plain run at k_out to the first step end past x1 = 1) is far off
    plain = it.integrate(DRIFT, [0.0, x20], [k_out], (0.0, 3.0), rtol=1e-6, atol=1e-9)
    late = plain.t[np.searchsorted(plain.t, 1.0)]
    assert late - 1.0 > 1e-3


def test_switch_located_at_tilted_boundary():
    k_out, k_in, x20, c = 0.7, 1.0, 1.5, 2.0  # d(x1 + x2)/dt > 0 on both sides: no sliding
    ring = np.array([[c, 0.0], [c + 20.0, -20.0], [c + 20.0, 20.0], [c - 20.0, 20.0]])  # x1 + x2 > c near the path
    sch = S.Schedule(index=0, inside=k_in, outside=k_out, i=0, j=1, rings=[ring])
    assert sch.initial_mode(np.array([0.0, x20])) == S.OUTSIDE
    ts = brentq(lambda t: t + x20 * math.exp(-k_out * t) - c, 0.0, 5.0, xtol=1e-15)
    tr = S.scheduled_integrate(DRIFT, [0.0, x20], [0.0], sch, (0.0, 4.0), t_eval=[4.0], rtol=1e-11, atol=1e-13)
    assert tr.n_switches == 1
    assert tr.switch_t[0] == pytest.approx(ts, abs=1e-9)
    x2_end = x20 * math.exp(-k_out * ts) * math.exp(-k_in * (4.0 - ts))
    assert tr.x[-1, 1] == pytest.approx(x2_end, rel=1e-8)


def test_hopf_schedule_globally_stabilising_when_cycle_inside():
    conv = it.EllipsoidStop.balls([[0.0, 0.0]], 0.05)
    rng = np.random.default_rng(1)
    X0 = rng.uniform(-3.0, 3.0, size=(400, 2))
    sch = S.Schedule(index=0, inside=-1.0, outside=1.0, i=0, j=1, rings=[disc(1.5)])
    ens = S.scheduled_ensemble(HOPF, X0, [0.0], sch, 60.0, converge=conv, rtol=1e-9, atol=1e-11)
    assert np.all(ens.converged)
    r0 = np.hypot(X0[:, 0], X0[:, 1])
    np.testing.assert_array_equal(ens.n_switches, np.where(r0 > 1.5, 1, 0))
    # the switch from r0 > R at mu = 1: r(t)^2 = 1 / (1 + (1/r0^2 - 1) exp(-2 t)) reaches R at
    # t = -ln((1/R^2 - 1)/(1/r0^2 - 1)) / 2; the ball of radius 0.05 at mu = -1:
    # r^2 = 1 / ((1/R^2 + 1) exp(2 t) - 1) = 0.05^2
    out = r0 > 1.5
    t_sw = -0.5 * np.log((1 / 1.5**2 - 1) / (1 / r0[out] ** 2 - 1))
    # the ball is checked at step ends: the run ends inside it, at r(t_end) of the closed form
    # (the polygon's radius is within 1.5 (1 - cos(pi/720)) = 1.4e-5 of R)
    r_end = 1.0 / np.sqrt((1 / 1.5**2 + 1) * np.exp(2 * (ens.t[out] - t_sw)) - 1)
    np.testing.assert_allclose(np.hypot(ens.x[out, 0], ens.x[out, 1]), r_end, rtol=1e-4)
    assert np.all(np.hypot(ens.x[:, 0], ens.x[:, 1]) < 0.05)


def test_hopf_schedule_fails_when_cycle_outside_and_finds_the_failing_starts():
    conv = it.EllipsoidStop.balls([[0.0, 0.0]], 0.05)
    rng = np.random.default_rng(2)
    X0 = rng.uniform(-2.0, 2.0, size=(300, 2))
    r0 = np.hypot(X0[:, 0], X0[:, 1])
    X0 = X0[np.abs(r0 - 0.5) > 1e-3]
    r0 = np.hypot(X0[:, 0], X0[:, 1])
    sch = S.Schedule(index=0, inside=-1.0, outside=1.0, i=0, j=1, rings=[disc(0.5)])
    ens = S.scheduled_ensemble(HOPF, X0, [0.0], sch, 40.0, converge=conv, rtol=1e-9, atol=1e-11)
    np.testing.assert_array_equal(ens.converged, r0 < 0.5)
    fail = ~ens.converged
    assert np.all(ens.status[fail] == it.T_END)
    np.testing.assert_allclose(np.hypot(ens.x[fail, 0], ens.x[fail, 1]), 1.0, atol=1e-6)  # on the cycle
    # the single run of a failing start agrees with its ensemble member
    k = int(np.nonzero(fail)[0][0])
    tr = S.scheduled_integrate(HOPF, X0[k], [0.0], sch, (0.0, 40.0), converge=conv, rtol=1e-9, atol=1e-11)
    assert tr.status == it.T_END and tr.n_switches == 0
    np.testing.assert_allclose(tr.x_final, ens.x[k], atol=1e-9)


def test_ensemble_matches_single_runs_with_switches():
    conv = it.EllipsoidStop.balls([[0.0, 0.0]], 0.05)
    X0 = np.array([[2.5, 0.3], [0.2, -0.1], [-1.9, 1.7]])
    sch = S.Schedule(index=0, inside=-1.0, outside=1.0, i=0, j=1, rings=[disc(1.5)])
    ens = S.scheduled_ensemble(HOPF, X0, [0.0], sch, 30.0, converge=conv, rtol=1e-9, atol=1e-11)
    for k in range(3):
        tr = S.scheduled_integrate(HOPF, X0[k], [0.0], sch, (0.0, 30.0), converge=conv, rtol=1e-9, atol=1e-11)
        assert tr.status == ens.status[k] and tr.n_switches == ens.n_switches[k]
        assert tr.t_final == pytest.approx(ens.t[k], abs=1e-12)


def test_sliding_chatters_without_hysteresis_and_band_stops_it():
    half = np.array([[-10.0, -10.0], [0.0, -10.0], [0.0, 10.0], [-10.0, 10.0]])  # S = {x1 < 0}
    sch = S.Schedule(index=0, inside=1.0, outside=-1.0, i=0, j=1, rings=[half], max_switches=200)
    tr = S.scheduled_integrate(SLIDE, [-0.5, 0.0], [0.0], sch, (0.0, 2.0), rtol=1e-10, atol=1e-12)
    assert tr.status == S.CHATTERING and tr.n_switches == 200
    assert tr.switch_t[0] == pytest.approx(0.5, abs=1e-10)
    assert tr.sliding_time == pytest.approx(tr.t_final - tr.switch_t[0], abs=1e-12)
    h = 0.1
    sch_h = S.Schedule(index=0, inside=1.0, outside=-1.0, i=0, j=1, rings=[half], hysteresis=h, max_switches=200)
    tr = S.scheduled_integrate(SLIDE, [-0.5, 0.0], [0.0], sch_h, (0.0, 2.0), rtol=1e-10, atol=1e-12)
    assert tr.status == it.T_END and tr.sliding_time == 0.0
    # out at x1 = 0 (t = 0.5), in at x1 = -h (0.6), out at 0 (0.7), ...: every h exactly
    np.testing.assert_allclose(tr.switch_t, 0.5 + h * np.arange(tr.n_switches), atol=1e-9)
    assert tr.n_switches == 15
    band = tr.x[tr.t >= 0.5, 0]  # after the first switch x1 stays in the band [-h, 0]
    assert band.min() > -h - 1e-9 and band.max() < 1e-9


def test_blended_rhs_limits_and_convergence_to_the_switched_run():
    sch = S.Schedule(index=0, inside=-1.0, outside=1.0, i=0, j=1, rings=[disc(1.5)])
    fb, q = S.blended_functions(HOPF, sch, [0.0], width=0.2)
    out = np.empty(2)
    ref = np.empty(2)
    for x, mu in (([0.5, 0.3], -1.0), ([2.0, -0.4], 1.0), ([1.35, 0.0], -1.0)):  # |d| >= w/2: the pure laws
        fb.rhs(np.array(x), q, out)
        _hopf(np.array(x), np.array([mu]), ref)
        np.testing.assert_allclose(out, ref, rtol=1e-14)
    fb.rhs(np.array([1.5, 0.0]), q, out)  # on the boundary: the mean gain mu = 0
    _hopf(np.array([1.5, 0.0]), np.array([0.0]), ref)
    np.testing.assert_allclose(out, ref, atol=1e-4)  # the polygon vertex is at (1.5, 0)
    # a narrow blend follows the switched run (difference O(w))
    te = np.linspace(0.0, 3.0, 7)
    sw = S.scheduled_integrate(HOPF, [2.5, 0.0], [0.0], sch, (0.0, 3.0), t_eval=te, rtol=1e-10, atol=1e-12)
    errs = []
    for w in (0.02, 0.002):
        fb, q = S.blended_functions(HOPF, sch, [0.0], width=w)
        bl = it.integrate(fb, [2.5, 0.0], q, (0.0, 3.0), t_eval=te, rtol=1e-10, atol=1e-12)
        errs.append(np.abs(bl.x - sw.x).max())
    assert errs[1] < 0.2 * errs[0] and errs[1] < 1e-3
