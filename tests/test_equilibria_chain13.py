"""The 13-state test system chain13: located folds and Hopf points against an independent
reduction to the actuator state u (equilibria have y = 0 and a static oscillator chain)."""

import numpy as np
import pytest
from scipy.optimize import brentq

from krit_cli.models import get_model
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.equilibria import continue_equilibrium
from krit_cli.numerics.core.newton import newton_equilibrium
from krit_cli.numerics.core.results import BranchStatus, ContinuationSettings, SpecialKind
from krit_cli.numerics.core.signatures import ModelFunctions

N = 6


@pytest.fixture(scope="module")
def setup():
    m = get_model("chain13")
    p = m.param_vector()
    x0 = newton_equilibrium(m.funcs, np.r_[-2.3, np.zeros(12)], p).x
    s = ContinuationSettings(param_min=-4.0, param_max=4.0, max_points=2000, ds_max=0.2)
    return m, p, continue_equilibrium(m.funcs, x0, p, 0, s)


def _static_chain(u, p):
    """x(u) of 0 = -k_i x_i - x_i^3 + kappa (x_{i-1} - 2 x_i + x_{i+1}) + b_i u (Newton), and dx/du."""
    kappa = p[3]
    k = 1.0 + 0.3 * np.arange(N)
    L = -2.0 * np.eye(N) + np.eye(N, k=1) + np.eye(N, k=-1)
    b = np.zeros(N)
    b[0] = 1.0
    x = np.zeros(N)
    for _ in range(100):
        G = -k * x - x**3 + kappa * L @ x + b * u
        J = -np.diag(k + 3 * x**2) + kappa * L
        dx = np.linalg.solve(J, -G)
        x += dx
        if np.max(np.abs(dx)) < 1e-15 * max(1.0, np.max(np.abs(x))):
            break
    J = -np.diag(k + 3 * x**2) + kappa * L
    return x, np.linalg.solve(J, -b)


def _mu(u, p):
    x, _ = _static_chain(u, p)
    return u**3 - 3 * u + p[2] * x[0]


def _dmu_du(u, p):
    _, dx = _static_chain(u, p)
    return 3 * u**2 - 3 + p[2] * dx[0]


def _state(u, p):
    x, _ = _static_chain(u, p)
    return np.r_[u, x, np.zeros(N)]


def test_chain13_jacobian_matches_fd():
    m = get_model("chain13")
    p = m.param_vector()
    x = np.random.default_rng(3).standard_normal(13)
    Jfd = np.empty((13, 13))
    from krit_cli.numerics.core.derivatives import jacobian_entry

    jacobian_entry(m.rhs, missing_jacobian, False, x, p, Jfd)
    np.testing.assert_allclose(m.jacobian(x, p), Jfd, atol=1e-8)


def test_chain13_branch_and_folds(setup):
    m, p, br = setup
    assert br.status == BranchStatus.RANGE and br.points[-1, 13] == 4.0
    # every point: y = 0 and mu = mu(u) of the reduced problem
    P = br.points
    assert np.max(np.abs(P[:, 7:13])) <= 1e-10
    for row in P[:: max(1, len(P) // 25)]:
        assert row[13] == pytest.approx(_mu(row[0], p), abs=1e-9)
    lps = sorted([s for s in br.special if s.kind == SpecialKind.LP], key=lambda s: s.x[0])
    assert len(lps) == 2
    for lp, bracket in zip(lps, [(-1.2, -0.7), (0.7, 1.2)]):
        u_ref = brentq(lambda u: _dmu_du(u, p), *bracket, xtol=1e-15, rtol=1e-15)
        assert lp.located
        assert lp.param == pytest.approx(_mu(u_ref, p), rel=1e-8)
        np.testing.assert_allclose(lp.x, _state(u_ref, p), atol=1e-8)


def test_chain13_hopf_points(setup):
    m, p, br = setup
    hbs = [s for s in br.special if s.kind == SpecialKind.HB]
    assert len(hbs) == 6
    for hb in hbs:
        w0 = hb.omega

        def re_crit(u):
            ev = np.linalg.eigvals(m.jacobian(_state(u, p), np.r_[_mu(u, p), p[1:]]))
            return ev[np.argmin(np.abs(ev - 1j * w0))].real

        u_ref = brentq(re_crit, hb.x[0] - 0.02, hb.x[0] + 0.02, xtol=1e-15, rtol=1e-15)
        assert hb.located
        assert hb.param == pytest.approx(_mu(u_ref, p), rel=1e-8)
        np.testing.assert_allclose(hb.x, _state(u_ref, p), atol=1e-8)
        assert np.isfinite(hb.l1) and hb.criticality in ("supercritical", "subcritical")
    # the system is odd-symmetric (x -> -x, mu -> -mu): Hopf points and l1 come in pairs
    params = sorted(h.param for h in hbs)
    np.testing.assert_allclose(params[:3], -np.array(params[::-1][:3]), rtol=1e-9)
    by_param = sorted(hbs, key=lambda h: h.param)
    for a, b in zip(by_param[:3], by_param[::-1][:3]):
        assert a.l1 == pytest.approx(b.l1, rel=1e-6)


def test_chain13_fd_jacobian_path_agrees(setup):
    m, p, br = setup
    fd = ModelFunctions(m.rhs, missing_jacobian, False)
    s = ContinuationSettings(param_min=-4.0, param_max=4.0, max_points=2000, ds_max=0.2)
    br2 = continue_equilibrium(fd, br.points[0, :13], p, 0, s)
    assert [sp.kind for sp in br2.special] == [sp.kind for sp in br.special]
    for a, b in zip(br.special, br2.special):
        assert b.param == pytest.approx(a.param, rel=1e-8)
        if a.kind == SpecialKind.HB:
            assert b.l1 == pytest.approx(a.l1, rel=1e-4)


def test_param_weight_does_not_move_special_points(setup):
    m, p, br = setup
    # weight 0.3 on the parameter: arclength steps stretch in mu; ds_max 0.05 keeps the Hopf points
    # 1.379 and 1.466 in different steps (two crossings inside one step cancel in any sign test)
    s = ContinuationSettings(param_min=-4.0, param_max=4.0, max_points=4000, ds_max=0.05, param_weight=0.3)
    br2 = continue_equilibrium(m.funcs, br.points[0, :13], p, 0, s)
    assert [sp.kind for sp in br2.special] == [sp.kind for sp in br.special]
    for a, b in zip(br.special, br2.special):
        assert b.param == pytest.approx(a.param, rel=1e-9)
