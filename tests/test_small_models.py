"""The two small TsAGI models (models/small_tsagi.py) and the equilibrium search on them.

Independent references:
* rapid roll: for fixed roll rate w the equilibrium equations are linear in
  (alpha, beta, w_z, w_y) plus a constant, so equilibria are the real roots of the degree-5
  polynomial det M(w) (5 x 5 matrix of the coefficients, built here from the published
  equations); also scipy fsolve and solve_ivp;
* delta wing: hand-derived Jacobian at the origin, det J(0) = sin(theta0) k C_lbeta0 (1 + k2)
  / tau1 (pitchfork at k2 = -1), symmetric equilibria beta = +-sqrt(-1 - k2).
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from krit_cli.models import builtin_names, get_model
from krit_cli.numerics.core.results import Stability
from krit_cli.numerics.equilibria.search import search_equilibria

RR_LOWER = np.array([-1.57, -1.0, -2.0, -2.0, -5.0])
RR_UPPER = -RR_LOWER


def source_rhs(x, d_b, d_e, d_n):
    """The published rapid-roll equations, controls in degrees (independent transcription)."""
    al, be, wz, wy, wx = x
    return np.array([
        -0.7 * al + wz - 0.002 * d_b - be * wx,
        -0.17 * be + wy - 0.0004 * d_n + al * wx,
        -2.0 * al - 0.4 * wz - 0.156 * d_b - 0.9 * wy * wx,
        -6.0 * be - 0.6 * wy + 0.055 * wx + 0.0035 * d_e - 0.05 * d_n + 0.8 * wx * wz,
        -15.5 * be - 0.7 * wy - 2.35 * wx - 0.5 * d_e - 0.07 * d_n,
    ])


def _coeff_matrix(w, d_b, d_e, d_n):
    """Rows: equations; columns: alpha, beta, w_z, w_y, 1 at roll rate w."""
    return np.array([
        [-0.7, -w, 1.0, 0.0, -0.002 * d_b],
        [w, -0.17, 0.0, 1.0, -0.0004 * d_n],
        [-2.0, 0.0, -0.4, -0.9 * w, -0.156 * d_b],
        [0.0, -6.0, 0.8 * w, -0.6, 0.055 * w + 0.0035 * d_e - 0.05 * d_n],
        [0.0, -15.5, 0.0, -0.7, -2.35 * w - 0.5 * d_e - 0.07 * d_n],
    ])


def rapid_roll_reference(d_b, d_e, d_n):
    """All real equilibria from the roots of det M(w) (degree 5), Newton-polished."""
    det = lambda w: np.linalg.det(_coeff_matrix(w, d_b, d_e, d_n))
    nodes = 10.0 * np.cos(np.pi * (np.arange(40) + 0.5) / 40)
    cheb = np.polynomial.Chebyshev.fit(nodes, [det(w) for w in nodes], 5, domain=[-10, 10])
    out = []
    for w in cheb.roots():
        if abs(w.imag) > 1e-6:
            continue
        w = w.real
        for _ in range(6):
            h = 1e-6
            w -= det(w) / ((det(w + h) - det(w - h)) / (2 * h))
        A = _coeff_matrix(w, d_b, d_e, d_n)
        y = np.linalg.solve(A[:4, :4], -A[:4, 4])
        out.append([*y, w])
    return np.array(out)


def _in_box(x, lo, hi):
    return bool(np.all(x >= lo) and np.all(x <= hi))


def test_models_registered():
    names = builtin_names()
    assert "rapid_roll_goman1986" in names and "delta_wing_rock" in names
    assert get_model("rapid_roll_goman1986").references
    assert get_model("delta_wing_rock").references


def test_rapid_roll_rhs_matches_source_in_degrees():
    m = get_model("rapid_roll_goman1986")
    rng = np.random.default_rng(1)
    for _ in range(5):
        x = rng.uniform(RR_LOWER, RR_UPPER)
        d = rng.uniform(-20, 20, 3)
        p = m.param_vector({"d_B": d[0], "d_E": d[1], "d_N": d[2]})  # interface: degrees
        assert np.allclose(p, np.radians(d), rtol=1e-15)
        assert np.allclose(m.evaluate(x, p), source_rhs(x, *d), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("name", ["rapid_roll_goman1986", "delta_wing_rock"])
def test_analytic_jacobian_vs_central_differences(name):
    m = get_model(name)
    rng = np.random.default_rng(2)
    p = m.param_vector({"k2": -2.5} if name == "delta_wing_rock" else {"d_E": -7.0, "d_B": 3.0, "d_N": 1.0})
    for _ in range(5):
        x = rng.uniform(-1.0, 1.0, m.n_states)
        J = m.jacobian(x, p)
        Jfd = np.empty_like(J)
        for j in range(m.n_states):
            h = 1e-6
            e = np.zeros(m.n_states)
            e[j] = h
            Jfd[:, j] = (m.evaluate(x + e, p) - m.evaluate(x - e, p)) / (2 * h)
        assert np.allclose(J, Jfd, rtol=1e-7, atol=1e-8)


@pytest.mark.parametrize("d_e", [0.0, -10.0, -20.0])
def test_rapid_roll_search_matches_elimination_reference(d_e):
    m = get_model("rapid_roll_goman1986")
    p = m.param_vector({"d_E": d_e})
    r = search_equilibria(m.funcs, p, RR_LOWER, RR_UPPER, None)
    ref = rapid_roll_reference(0.0, d_e, 0.0)
    ref_in = np.array([x for x in ref if _in_box(x, RR_LOWER, RR_UPPER)])
    found_in = r.solutions[r.inside]
    assert found_in.shape == ref_in.shape
    for x in ref_in:
        assert np.min(np.max(np.abs(found_in - x), axis=1)) < 1e-9
    assert np.all(r.residuals < 1e-10)
    for x in r.solutions:
        assert np.max(np.abs(source_rhs(x, 0.0, d_e, 0.0))) < 1e-10
    if d_e == 0.0:
        # origin + two mirror pairs of roll-coupling equilibria
        assert found_in.shape[0] == 5
        assert np.any(np.all(np.abs(found_in) < 1e-12, axis=1))
        assert r.stability[np.argmin(np.max(np.abs(r.solutions), axis=1))] == Stability.STABLE


@pytest.mark.parametrize("d_e", [0.0, -10.0])
def test_rapid_roll_roots_confirmed_by_fsolve_and_simulation(d_e):
    m = get_model("rapid_roll_goman1986")
    p = m.param_vector({"d_E": d_e})
    r = search_equilibria(m.funcs, p, RR_LOWER, RR_UPPER, None)
    f = lambda x: source_rhs(x, 0.0, d_e, 0.0)
    rng = np.random.default_rng(3)
    width = RR_UPPER - RR_LOWER
    n_stable = 0
    for x, st, ev in zip(r.solutions, r.stability, r.eigenvalues):
        x0 = x + 1e-3 * width * rng.uniform(-1, 1, 5)
        xs, info, ier, msg = fsolve(f, x0, xtol=1e-12, full_output=True)
        # ier 3 = "no further improvement possible": accepted only at a tiny residual
        assert ier in (1, 3), msg
        assert np.max(np.abs(f(xs))) < 1e-10
        assert np.max(np.abs(xs - x)) < 1e-9
        # independent stability check: numpy eigenvalues of a central-difference Jacobian
        Jfd = np.column_stack([(f(x + h) - f(x - h)) / 2e-6 for h in 1e-6 * np.eye(5)])
        assert (np.max(np.linalg.eigvals(Jfd).real) < 0) == (st == Stability.STABLE)
        if st == Stability.STABLE:
            n_stable += 1
            decay = -np.max(ev.real)
            t_end = 40.0 / decay
            sol = solve_ivp(lambda t, y: f(y), (0.0, t_end), x + 1e-3 * rng.uniform(-1, 1, 5),
                            rtol=1e-10, atol=1e-12, method="LSODA")
            assert sol.success
            assert np.max(np.abs(sol.y[:, -1] - x)) < 1e-8
    assert n_stable >= 1


def test_rapid_roll_aileron_gives_autorotation():
    """With aileron the origin is no equilibrium; a stable rolling equilibrium w_x != 0 exists."""
    m = get_model("rapid_roll_goman1986")
    r = search_equilibria(m.funcs, m.param_vector({"d_E": -10.0}), RR_LOWER, RR_UPPER, None)
    stable = r.solutions[(r.stability == Stability.STABLE) & r.inside]
    assert stable.shape[0] == 1
    assert stable[0, 4] > 1.0  # steady roll rate (rad/s)
    assert np.all(np.abs(r.solutions[:, 4]) > 1.0)


def test_delta_wing_origin_and_jacobian():
    m = get_model("delta_wing_rock")
    k, th, clb, clp, tau = 0.008, 0.5, -0.4, -0.1, 10.0
    for k2 in (-4.0, -1.0, 0.0, 1.5, 4.0):
        p = m.param_vector({"k2": k2})
        assert np.array_equal(m.evaluate(np.zeros(3), p), np.zeros(3))
        J_hand = np.array([
            [0.0, math.sin(th), 0.0],
            [k * clb, k * clp, k],
            [k2 * clb / tau, 0.0, -1.0 / tau],
        ])
        J = m.jacobian(np.zeros(3), p)
        assert np.allclose(J, J_hand, rtol=1e-15, atol=1e-18)
        ev = np.sort_complex(np.linalg.eigvals(J))
        ev_hand = np.sort_complex(np.roots(np.poly(J_hand)))
        assert np.allclose(ev, ev_hand, atol=1e-10)
        det_closed = math.sin(th) * k * clb * (1.0 + k2) / tau
        assert abs(np.linalg.det(J) - det_closed) < 1e-15


def test_delta_wing_pitchfork_at_k2_minus_one():
    m = get_model("delta_wing_rock")
    det = lambda k2: np.linalg.det(m.jacobian(np.zeros(3), m.param_vector({"k2": k2})))
    assert abs(det(-1.0)) < 1e-18
    assert det(-1.01) * det(-0.99) < 0
    # one real eigenvalue crosses zero at k2 = -1
    ev = np.linalg.eigvals(m.jacobian(np.zeros(3), m.param_vector({"k2": -1.0})))
    assert np.min(np.abs(ev)) < 1e-14


@pytest.mark.parametrize("k2, deflation", [(-3.0, False), (-2.0, False), (-1.2, True), (0.0, False), (2.0, False)])
def test_delta_wing_search_closed_form(k2, deflation):
    m = get_model("delta_wing_rock")
    p = m.param_vector({"k2": k2})
    r = search_equilibria(m.funcs, p, [-2.0] * 3, [2.0] * 3, None, deflation=deflation)
    expected = [np.zeros(3)]
    if k2 < -1.0:
        b = math.sqrt(-1.0 - k2)
        expected += [np.array([b, 0.0, 0.4 * b]), np.array([-b, 0.0, -0.4 * b])]
    assert r.n_solutions == len(expected)
    for e in expected:
        assert np.min(np.max(np.abs(r.solutions - e), axis=1)) < 1e-10
    origin = int(np.argmin(np.max(np.abs(r.solutions), axis=1)))
    ev = np.linalg.eigvals(m.jacobian(np.zeros(3), p))
    assert (r.stability[origin] == Stability.STABLE) == (np.max(ev.real) < 0)
    if k2 < -1.0:
        assert r.stability[origin] == Stability.APERIODIC  # det J(0) < 0 past the pitchfork
