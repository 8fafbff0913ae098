"""models/aircraft/trim.py on closed-form systems: solutions, bounds, no-trim statuses, cache."""

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from numba import njit

from krit_cli.models import get_model
from krit_cli.numerics.core.signatures import RHS_SIG
from krit_cli.models.aircraft.trim import KIN_GAMMA, KIN_RATES, TrimProblem, TrimStatus, solve_trim, trim_residual


@pytest.fixture(scope="module")
def saddle():
    return get_model("saddle_node")  # x' = mu - x^2, y' = -y


def _prob(model, mu, free_x=(0, 1), free_p=(), lower=None, upper=None, x0=(0.0, 0.0)):
    n = len(free_x) + len(free_p)
    return TrimProblem(np.array(x0, float), np.array([mu]), list(free_x), list(free_p), [0, 1],
                       np.full(n, -np.inf) if lower is None else lower, np.full(n, np.inf) if upper is None else upper)


def test_equilibrium_of_saddle_node(saddle):
    r = solve_trim(saddle.rhs, _prob(saddle, 4.0), [1.5, 0.3])
    assert r.status == TrimStatus.CONVERGED, r.message
    assert r.x[0] == pytest.approx(2.0, abs=1e-12) and abs(r.x[1]) < 1e-12
    assert r.residual < 1e-12 and np.max(np.abs(r.derivative)) < 1e-12


def test_parameter_as_unknown(saddle):
    r = solve_trim(saddle.rhs, _prob(saddle, 0.0, free_x=(1,), free_p=(0,), x0=(3.0, 0.0)), [0.2, 1.0])
    assert r.ok and r.p[0] == pytest.approx(9.0, abs=1e-11)
    assert r.unknowns["p[0]"] == pytest.approx(9.0, abs=1e-11)


def test_no_equilibrium_reports_least_squares_minimum(saddle):
    """mu = -1: no real equilibrium; min over x of |mu - x^2| is 1 at x = 0."""
    r = solve_trim(saddle.rhs, _prob(saddle, -1.0), [0.7, 0.1])
    assert r.status == TrimStatus.NO_TRIM and not r.ok
    assert r.residual == pytest.approx(1.0, abs=1e-8)
    assert abs(r.x[0]) < 1e-4 and "no trim" in r.message


def test_bound_that_prevents_the_trim(saddle):
    """mu = 4 with 0 <= x <= 1: best is x = 1 on the bound, residual 3."""
    r = solve_trim(saddle.rhs, _prob(saddle, 4.0, lower=np.array([0.0, -1.0]), upper=np.array([1.0, 1.0])), [0.5, 0.5])
    assert r.status == TrimStatus.NO_TRIM_AT_LIMIT
    assert r.at_bounds == ["x[0]"] and r.residual == pytest.approx(3.0, abs=1e-8)
    assert "x[0]" in r.message


def test_trim_on_a_bound_is_still_a_trim(saddle):
    r = solve_trim(saddle.rhs, _prob(saddle, 4.0, lower=np.array([0.0, -1.0]), upper=np.array([2.0, 1.0])), [0.5, 0.5])
    assert r.status == TrimStatus.CONVERGED and r.at_bounds == ["x[0]"] and r.x[0] == pytest.approx(2.0, abs=1e-12)


@njit(RHS_SIG)
def _sqrt_model(x, p, out):
    out[0] = math.sqrt(x[0]) - p[0]


def test_nonfinite_residual_is_reported():
    prob = TrimProblem(np.array([0.0]), np.array([1.0]), [0], [], [0], [-np.inf], [np.inf])
    r = solve_trim(_sqrt_model, prob, [-1.0])
    assert r.status == TrimStatus.NONFINITE and "non-finite" in r.message


@njit(RHS_SIG)
def _rates(x, p, out):
    """states alpha, beta, p, q, r, theta, phi: out = state (to read back what the solver imposed)."""
    for i in range(x.shape[0]):
        out[i] = x[i]


def test_kinematic_constraints_closed_form():
    """p, q, r from the rotation rate; the flight-path-angle equation of Stevens & Lewis sec. 3.6."""
    al, be, th, ph, om, gam = 0.3, -0.1, 0.2, 0.6, 0.4, 0.05
    x0 = np.array([al, be, 0.0, 0.0, 0.0, th, ph])
    kin = np.array([KIN_RATES | KIN_GAMMA, 0, 1, 2, 3, 4, 5, 6])
    res = np.empty(8)
    trim_residual(_rates, x0, np.zeros(1), np.zeros(0, np.int64), np.zeros(0, np.int64),
                  np.arange(7), kin, np.array([gam, om]), np.zeros(0), res)
    np.testing.assert_allclose(res[2:5], om * np.array([-math.sin(th), math.sin(ph) * math.cos(th),
                                                       math.cos(ph) * math.cos(th)]), atol=1e-16)
    # flight-path angle from the velocity direction rotated to the vertical (independent DCM route)
    vb = np.array([math.cos(al) * math.cos(be), math.sin(be), math.sin(al) * math.cos(be)])
    cph, sph, cth, sth = math.cos(ph), math.sin(ph), math.cos(th), math.sin(th)
    C = np.array([[cth, sph * sth, cph * sth], [0, cph, -sph], [-sth, sph * cth, cph * cth]])
    climb = -(C @ vb)[2]  # sin(gamma) = -v_down / V
    assert res[7] == pytest.approx(math.sin(gam) - climb, abs=1e-15)


def test_second_process_hits_the_cache():
    code = textwrap.dedent(
        """
        import numpy as np
        from krit_cli.models import get_model
        from krit_cli.models.aircraft.trim import TrimProblem, solve_trim, trim_residual, trim_jacobian
        m = get_model("saddle_node")
        prob = TrimProblem(np.zeros(2), np.array([4.0]), [0, 1], [], [0, 1], [-np.inf] * 2, [np.inf] * 2)
        r = solve_trim(m.rhs, prob, [1.5, 0.1])
        print(sum(trim_residual.stats.cache_hits.values()), sum(trim_jacobian.stats.cache_hits.values()),
              sum(trim_residual.stats.cache_misses.values()))
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    assert int(out[0]) >= 1 and int(out[1]) >= 1 and int(out[2]) == 0
