"""The flow-map certified neighbourhood (numerics/scheduling/settle.py) and the tiled ensemble
(numerics/scheduling/ensemble.py) against closed forms and a second computation.

* subcritical Hopf r' = r (mu + r^2), theta' = 1, mu = -1 (basin r < 1, unstable cycle r = 1):
  u = r^2 obeys u' = -2u + 2u^2, u(T) = 1 / (1 + (1/u0 - 1) exp(2T)); with T = ln 2 / 2 (the
  rule T = ln 2 / (2 |sigma|)) the test u(T) <= 0.9 u0 holds exactly for u0 <= 1 - (1/0.9 - 1)
  = 0.8889; the modal Lyapunov matrix is the identity (V = u), so the level found by the shell
  samples (0.1, 0.3, 0.55, 0.8, 1.0) x c and the halving rule is known in closed form;
* the projection cap of the disc V < c in the square |x_i| < a is a^2;
* the ensemble of a tile is bit-identical to the same starts in another tile, order, thread
  count; classifying on the larger set changes no classification of 400 starts and never
  classifies later.
"""

import math

import numba
import numpy as np
import pytest
from numba import njit

from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions
from krit_cli.numerics.scheduling import switched as S
from krit_cli.numerics.scheduling.ensemble import EnsembleOptions, EnsembleProblem, ensemble
from krit_cli.numerics.scheduling.settle import projection_cap, settled_set
from krit_cli.numerics.trajectories import integrate as it


@njit(RHS_SIG, cache=True)
def _subhopf(x, p, out):
    r2 = x[0] * x[0] + x[1] * x[1]
    out[0] = p[0] * x[0] - x[1] + x[0] * r2
    out[1] = x[0] + p[0] * x[1] + x[1] * r2


@njit(RHS_SIG, cache=True)
def _hopf(x, p, out):
    r2 = x[0] * x[0] + x[1] * x[1]
    out[0] = p[0] * x[0] - x[1] - x[0] * r2
    out[1] = x[0] + p[0] * x[1] - x[1] * r2


SUB = ModelFunctions(_subhopf, missing_jacobian, False)
HOPF = ModelFunctions(_hopf, missing_jacobian, False)
KW = dict(rtol=1e-10, atol=1e-12, bound=1e3)


def square(a):
    return np.array([[-a, -a], [a, -a], [a, a], [-a, a]], dtype=float)


def disc(radius, m=720):
    th = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    return np.column_stack([radius * np.cos(th), radius * np.sin(th)])


def _sched(rings, inside=-1.0, outside=1.0):
    return S.Schedule(index=0, inside=inside, outside=outside, i=0, j=1, rings=rings)


def test_projection_cap_of_a_disc_in_a_square():
    for a in (0.4, 1.2, 3.0):
        cap = projection_cap(np.zeros(2), np.eye(2), _sched([square(a)]))
        assert cap == pytest.approx(a * a, rel=2e-3) and cap < a * a
    assert projection_cap(np.array([5.0, 0.0]), np.eye(2), _sched([square(1.0)])) == 0.0  # centre outside S


@pytest.mark.parametrize("a, factor", [(3.0, 0.025), (1.2, 0.2), (0.4, 0.5)])
def test_settled_level_of_subcritical_hopf_in_closed_form(a, factor):
    # a = 3: cap 9, every shell has u0 >= 0.9 > 0.8889 -> fails; retest at 0.5 * 0.9 = 0.45 passes,
    #        level = 0.5 * 0.45 = 0.025 cap.
    # a = 1.2: cap 1.44, shells 1.152 and 1.44 fail, 0.792 passes -> retest at 0.5 * 1.152 -> level 0.2 cap.
    # a = 0.4: cap 0.16, every shell passes -> level 0.5 cap (the projection bounds it, not the flow).
    ss = settled_set(SUB, np.zeros(2), np.array([-1.0]), _sched([square(a)]), **KW)
    assert ss is not None
    np.testing.assert_allclose(ss.P, np.eye(2), atol=1e-12)
    assert ss.T == pytest.approx(math.log(2.0) / 2.0, rel=1e-6)
    assert ss.level == pytest.approx(factor * ss.projection_cap, rel=1e-9)
    assert ss.level < 1.0  # inside the exact basin r < 1
    # the worst sampled ratio is the closed form's at the outermost shell of the retested level
    u0 = ss.level / 0.5
    assert ss.worst_ratio == pytest.approx(1.0 / (u0 + (1.0 - u0) * math.exp(2.0 * ss.T)), rel=1e-6)


def test_unstable_inside_law_has_no_settled_set():
    assert settled_set(SUB, np.zeros(2), np.array([0.5]), _sched([square(1.0)]), **KW) is None


def _hopf_problem(R, stop):
    return EnsembleProblem(HOPF, np.array([0.0]), _sched([disc(R)]), stop)


def test_tiles_are_bit_identical_to_the_whole_ensemble():
    rng = np.random.default_rng(4)
    X0 = rng.uniform(-3.0, 3.0, size=(40, 2))
    prob = _hopf_problem(1.5, it.EllipsoidStop.balls([[0.0, 0.0]], 0.05))
    opt = EnsembleOptions(60.0, dict(rtol=1e-9, atol=1e-11), chunk=1)
    whole = ensemble(X0, prob, opt)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        order = np.r_[np.arange(25, 40), np.arange(0, 25)][::-1]
        a = ensemble(X0[order[:17]], prob, opt)
        b = ensemble(X0[order[17:]], prob, opt)
    finally:
        numba.set_num_threads(old)
    for name in ("x", "t", "status", "n_switches", "final_mode", "n_rhs", "n_steps"):
        tiled = np.concatenate([getattr(a, name), getattr(b, name)])
        got = np.empty_like(tiled)
        got[order] = tiled
        np.testing.assert_array_equal(got, getattr(whole, name), err_msg=name)


@pytest.mark.parametrize("R", [1.5, 0.5])
def test_settled_set_changes_no_classification_of_400_starts(R):
    rng = np.random.default_rng(7)
    X0 = rng.uniform(-2.5, 2.5, size=(400, 2))
    r0 = np.hypot(X0[:, 0], X0[:, 1])
    X0 = X0[np.abs(r0 - R) > 1e-3][:400]
    small = it.EllipsoidStop.balls([[0.0, 0.0]], 0.05)
    ss = settled_set(HOPF, np.zeros(2), np.array([-1.0]), _sched([disc(R)]), **KW)
    assert ss is not None and ss.level > 0.05**2
    both = it.EllipsoidStop(np.zeros((2, 2)), np.stack([np.eye(2), ss.P]), np.array([0.05**2, ss.level]))
    opt = EnsembleOptions(40.0, dict(rtol=1e-9, atol=1e-11))
    before = ensemble(X0, _hopf_problem(R, small), opt)
    after = ensemble(X0, _hopf_problem(R, both), opt)
    np.testing.assert_array_equal(after.converged, before.converged)
    if R < 1.0:  # the closed form: exactly the starts outside S fail (they settle on the cycle r = 1)
        np.testing.assert_array_equal(after.converged, np.hypot(X0[:, 0], X0[:, 1]) < R)
    else:
        assert after.converged.all()
    ok = after.converged
    assert np.all(after.t[ok] <= before.t[ok] + 1e-12)
    assert np.all(after.t[ok] < before.t[ok] - 1.0)  # the larger set is entered over 1 s earlier
    assert after.n_rhs.sum() < before.n_rhs.sum()
