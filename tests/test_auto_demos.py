"""AUTO-07p demos as built-in models (ab_reaction with the demo's p3 = 3; auto_pp2, auto_pp3, auto_abc).

Every reference is derived here independently of the continuation code:
* ab (p2 = 14, p3 = 3): on the branch u1 = a u2, a = (1 + p3)/p2; folds where a u2^2 - u2 + 1 = 0
  (none for a > 1/4, so none at p3 = 3); Hopf where p2 u1^2 - (p2 + 1 + p3) u1 + (2 + p3) = 0
  with det J = 1 + p3 - p2 u1 (1 - u1) > 0, p1 = u1 / (1 - u1) e^{-u2}.
* pp2 (p2 = 3, p3 = 5, p4 = 3): trivial branch u = 0 with J11 = p2 - p1 p3: branch point at
  p1 = p2/p3. Coexistence branch u1 = 1/p4, u2 = p2 (1 - u1) - p1 (1 - e^{-p3 u1}) / u1, where
  J22 = 0 and det J = u1 p4 u2 > 0: Hopf where J11 = 0, i.e. p1 = 1 / (3 - 8 e^{-5/3});
  branch point where u2 = 0: p1 = p2 u1 (1 - u1) / (1 - e^{-p3 u1}).
* pp3 (defaults of the demo): branch u3 = 0, u1 = 1 - p4 u2,
  p1(u2) = u2 (p4 u1 - p2) / (1 - e^{-p6 u2}); branch point where J33 = -p3 + p5 u2 = 0.
* abc: with q = D e^{x3}: x1 = q/(1+q), x2 = q/((1+q)(1+s q)), (1+beta) x3 = g(q) =
  B q (1/(1+q) + alpha s q/((1+q)(1+s q))), D = q e^{-x3}; Hopf points where the Hurwitz
  determinant a1 a2 - a3 of the characteristic polynomial vanishes (Jacobian by complex step of
  the demo's equations written out here).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from krit_cli.models import get_model
from krit_cli.numerics.core.results import ContinuationSettings, SpecialKind
from krit_cli.numerics.equilibria import continue_equilibrium

TOL = 1e-8  # relative, on located parameters and states


def _kinds(br, kind):
    return sorted((s for s in br.special if s.kind == kind), key=lambda s: s.param)


def _fd_check(model, x, p):
    """Analytic Jacobian against central differences (step 1e-6, agreement 1e-7)."""
    x = np.asarray(x, float)
    n = len(x)
    J = np.zeros((n, n))
    model.jac(x, np.asarray(p, float), J)
    F = np.zeros((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1e-6
        F[:, k] = (model.evaluate(x + e, p) - model.evaluate(x - e, p)) / 2e-6
    np.testing.assert_allclose(J, F, rtol=1e-7, atol=1e-7)


def test_ab_reaction_defaults_are_auto_demo_ab():
    m = get_model("ab_reaction")
    d = {q.name: q.default for q in m.parameters}
    assert d == {"p1": 0.0, "p2": 14.0, "p3": 3.0}
    assert "'ab'" in m.description and "abc" not in m.description


def test_ab_reaction_default_p3_hopf_points_closed_form():
    m = get_model("ab_reaction")
    p = m.param_vector({})
    p2, p3 = p[1], p[2]
    br = continue_equilibrium(m.funcs, [0.0, 0.0], p, 0,
                              ContinuationSettings(param_min=0.0, param_max=0.4, ds_max=0.05, max_points=3000))
    a = (1 + p3) / p2
    assert 1 - 4 * a < 0 and not _kinds(br, SpecialKind.LP)  # no folds at p3 = 3
    u1 = np.sort(np.roots([p2, -(p2 + 1 + p3), 2 + p3]).real)
    assert np.all(1 + p3 - p2 * u1 * (1 - u1) > 0)
    p1 = u1 / (1 - u1) * np.exp(-u1 / a)
    hbs = _kinds(br, SpecialKind.HB)
    assert len(hbs) == 2
    np.testing.assert_allclose([h.param for h in hbs], p1, rtol=TOL)
    np.testing.assert_allclose([h.x[0] for h in hbs], u1, rtol=TOL)


@pytest.mark.parametrize("name,x,p", [
    ("auto_pp2", [0.3, 0.7], [0.4, 3.0, 5.0, 3.0]),
    ("auto_pp3", [0.4, 0.2, 0.3], [0.3, 0.25, 0.5, 4.0, 3.0, 5.0]),
    ("auto_abc", [0.5, 0.4, 2.0], [0.2, 1.0, 1.55, 8.0, 0.04]),
])
def test_demo_equations_and_jacobians(name, x, p):
    m = get_model(name)
    u = np.array(x)
    if name == "auto_pp2":
        ref = [p[1] * u[0] * (1 - u[0]) - u[0] * u[1] - p[0] * (1 - np.exp(-p[2] * u[0])),
               -u[1] + p[3] * u[0] * u[1]]
        assert [q.default for q in m.parameters] == [0.0, 3.0, 5.0, 3.0]
    elif name == "auto_pp3":
        ref = [u[0] * (1 - u[0]) - p[3] * u[0] * u[1],
               -p[1] * u[1] + p[3] * u[0] * u[1] - p[4] * u[1] * u[2] - p[0] * (1 - np.exp(-p[5] * u[1])),
               -p[2] * u[2] + p[4] * u[1] * u[2]]
        assert [q.default for q in m.parameters] == [0.0, 0.25, 0.5, 4.0, 3.0, 5.0]
    else:
        ref = _abc_rhs(u, p)
        assert [q.default for q in m.parameters] == [0.0, 1.0, 1.55, 8.0, 0.04]
    np.testing.assert_allclose(m.evaluate(u, p), ref, rtol=1e-14, atol=1e-14)
    _fd_check(m, u, p)


def test_pp2_branch_points_and_hopf_closed_form():
    m = get_model("auto_pp2")
    s = ContinuationSettings(param_min=0.0, param_max=1.2, ds=0.02, ds_max=0.06, max_points=2000)
    trivial = continue_equilibrium(m.funcs, [0.0, 0.0], m.param_vector({}), 0, s)
    bps = _kinds(trivial, SpecialKind.BP)
    assert len(bps) == 1 and bps[0].param == pytest.approx(3.0 / 5.0, rel=TOL)
    # coexistence branch u1 = 1/3 from p1 = 0.3
    e = np.exp(-5.0 / 3.0)
    p1 = 0.3
    u2 = 2.0 - 3.0 * p1 * (1 - e)
    br = continue_equilibrium(m.funcs, [1 / 3, u2], m.param_vector({"p1": p1}), 0,
                              ContinuationSettings(param_min=0.3, param_max=1.2, ds=0.02, ds_max=0.06,
                                                   max_points=2000))
    np.testing.assert_allclose(br.points[:, 0], 1 / 3, rtol=1e-10)
    hbs = _kinds(br, SpecialKind.HB)
    assert len(hbs) == 1 and hbs[0].param == pytest.approx(1.0 / (3.0 - 8.0 * e), rel=TOL)
    bps = _kinds(br, SpecialKind.BP)
    assert len(bps) == 1 and bps[0].param == pytest.approx((2 / 3) / (1 - e), rel=TOL)
    assert abs(bps[0].x[1]) < 1e-8


def test_pp3_branch_point_closed_form():
    m = get_model("auto_pp3")
    p2, p3, p4, p5, p6 = 0.25, 0.5, 4.0, 3.0, 5.0

    def p1_of(u2):
        return u2 * (p4 * (1 - p4 * u2) - p2) / (1 - np.exp(-p6 * u2))

    trivial = continue_equilibrium(m.funcs, [1.0, 0.0, 0.0], m.param_vector({}), 0,
                                   ContinuationSettings(param_min=0.0, param_max=1.0, ds=0.01, ds_max=0.02,
                                                        max_points=2000))
    bps = _kinds(trivial, SpecialKind.BP)
    assert len(bps) == 1 and bps[0].param == pytest.approx((p4 - p2) / p6, rel=TOL)
    u2 = 0.1
    br = continue_equilibrium(m.funcs, [1 - p4 * u2, u2, 0.0], m.param_vector({"p1": p1_of(u2)}), 0,
                              ContinuationSettings(param_min=0.2, param_max=0.7, ds=0.01, ds_max=0.02,
                                                   max_points=2000, direction=-1))
    bps = _kinds(br, SpecialKind.BP)
    assert len(bps) == 1
    assert bps[0].param == pytest.approx(p1_of(p3 / p5), rel=TOL)
    np.testing.assert_allclose(bps[0].x, [1 - p4 * p3 / p5, p3 / p5, 0.0], rtol=TOL, atol=1e-10)


def _abc_rhs(x, p):
    d, alpha, beta, b, s = p
    e = np.exp(x[2])
    x1c = 1 - x[0]
    return np.array([-x[0] + d * x1c * e, -x[1] + d * e * (x1c - s * x[1]),
                     -x[2] - beta * x[2] + d * b * e * (x1c + alpha * s * x[1])])


def test_abc_four_hopf_points_closed_form():
    m = get_model("auto_abc")
    al, be, B, s = 1.0, 1.55, 8.0, 0.04

    def eq(q):
        t = B * (q / (1 + q) + al * s * q * q / ((1 + q) * (1 + q * s))) / (1 + be)
        return np.array([q / (1 + q), q / ((1 + q) * (1 + q * s)), t]), q * np.exp(-t)

    def hurwitz(q):
        x, d = eq(q)
        A = np.array([np.imag(_abc_rhs(x + 1e-20j * np.eye(3)[k], (d, al, be, B, s))) / 1e-20
                      for k in range(3)]).T
        a2 = sum(np.linalg.det(A[np.ix_(ij, ij)]) for ij in ((0, 1), (0, 2), (1, 2)))
        return -np.trace(A) * a2 + np.linalg.det(A)

    qs = np.logspace(-3, 3, 4001)
    v = np.array([hurwitz(q) for q in qs])
    roots = [brentq(hurwitz, qs[i], qs[i + 1], xtol=1e-14) for i in np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0]]
    ref = [eq(q) for q in roots]
    ref = [r for r in ref if r[1] <= 0.4]
    assert len(ref) == 4  # AUTO's demo abc: four Hopf points for 0 < D < 0.4
    br = continue_equilibrium(m.funcs, [0.0, 0.0, 0.0], m.param_vector({}), 0,
                              ContinuationSettings(param_min=0.0, param_max=0.4, ds=0.02, ds_max=0.1,
                                                   max_points=3000))
    hbs = sorted(_kinds(br, SpecialKind.HB), key=lambda h: h.x[2])
    assert len(hbs) == 4
    for (x, d), h in zip(ref, hbs):
        assert h.located and h.param == pytest.approx(d, rel=TOL)
        np.testing.assert_allclose(h.x, x, rtol=TOL)
