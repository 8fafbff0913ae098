"""Fold and Hopf curves in two parameters (numerics/curves/continuation.py) against closed forms.

References (all independent of the code under test):
* cusp normal form x' = b1 + b2 x - x^3, y' = -y: fold curve b2 = 3 x^2, b1 = -2 x^3
  (27 b1^2 = 4 b2^3), cusp at the origin;
* A->B reaction (ab_reaction) at p3 = 2: on equilibria u1 = (1 + p3) u2 / p2,
  p1 = u1 e^{-u2} / (1 - u1); with E = p1 e^{u2} = u1 / (1 - u1),
  det A = (1 + p3)(1 - u2 + E), tr A = (1 + p3)(u2 - 1) - 1 - E. Hence
    fold:  u1 = 1 - 1/u2, p1 = (u2 - 1) e^{-u2}, p2 = (1 + p3) u2^2 / (u2 - 1)   (u2 > 1),
           cusp where dp1/du2 = dp2/du2 = 0: u2 = 2;
    Hopf:  E = (1 + p3)(u2 - 1) - 1, u1 = E / (1 + E), p1 = E e^{-u2}, p2 = (1 + p3) u2 (1 + E) / E,
           kappa = det A = (1 + p3)(p3 (u2 - 1) - 1);
    BT:    u2 = 1 + 1/p3 = 1.5, u1 = 1/3, p1 = e^{-1.5}/2, p2 = 13.5;
  the Bautin point: zero of the planar Lyapunov quantity of Guckenheimer & Holmes (1983,
  eq. 3.4.11), evaluated from sympy derivatives of the model (not the code under test);
* Brusselator: Hopf curve b = 1 + a^2, omega = a, equilibrium (a, b/a);
* Hopf normal form with a shifted equilibrium and parameter-dependent frequency
  (module model ``_bautin``): Hopf curve mu = c^2, omega = 1 + c^2, l1 = c / omega, GH at c = 0;
* fold-Hopf model (``_zero_hopf``): fold curve b1 = 0 with ZH at b2 = 0; Hopf curve b1 = x^2,
  b2 = -x ending at the same ZH point;
* two uncoupled Hopf normal forms (``_double_hopf``): Hopf curve b1 = 0, double Hopf at b2 = 0;
* a circle of Hopf points mu = 1 - b1^2 - b2^2 (``_hopf_circle``): a closed curve.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from numba import njit

from krit_cli.models import get_model
from krit_cli.numerics.curves.continuation import (
    CurveSettings,
    CurveSpecialKind,
    continue_fold_curve,
    continue_hopf_curve,
)
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.results import BranchStatus
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions

TOL = 1e-8


# ------------------------------------------------------------------ test models


@njit(RHS_SIG, cache=True)
def _cusp(x, p, out):
    out[0] = p[0] + p[1] * x[0] - x[0] ** 3
    out[1] = -x[1]


@njit(RHS_SIG, cache=True)
def _bautin(x, p, out):
    # z' = (mu - c^2 + i (1 + mu)) z + (c + i d) |z|^2 z + e |z|^4 z, z = (x0 - mu) + i x1
    mu, c, d, e = p[0], p[1], p[2], p[3]
    a = x[0] - mu
    b = x[1]
    r2 = a * a + b * b
    al = mu - c * c
    om = 1.0 + mu
    out[0] = al * a - om * b + r2 * (c * a - d * b) + e * r2 * r2 * a
    out[1] = om * a + al * b + r2 * (d * a + c * b) + e * r2 * r2 * b


@njit(RHS_SIG, cache=True)
def _zero_hopf(x, p, out):
    b1, b2 = p[0], p[1]
    out[0] = b1 - x[0] * x[0]
    m = b2 + x[0]
    out[1] = m * x[1] - x[2] + x[1] * x[1]
    out[2] = x[1] + m * x[2] - x[2] * (x[1] * x[1] + x[2] * x[2])


@njit(RHS_SIG, cache=True)
def _double_hopf(x, p, out):
    b1, b2 = p[0], p[1]
    r1 = x[0] * x[0] + x[1] * x[1]
    r2 = x[2] * x[2] + x[3] * x[3]
    out[0] = b1 * x[0] - x[1] - r1 * x[0] + 0.3 * x[2] * x[2]
    out[1] = x[0] + b1 * x[1] - r1 * x[1]
    out[2] = b2 * x[2] - 2.0 * x[3] - r2 * x[2]
    out[3] = 2.0 * x[2] + b2 * x[3] - r2 * x[3] + 0.5 * x[0] * x[1]


@njit(RHS_SIG, cache=True)
def _hopf_circle(x, p, out):
    mu = 1.0 - p[0] * p[0] - p[1] * p[1]
    r2 = x[0] * x[0] + x[1] * x[1]
    out[0] = mu * x[0] - x[1] - r2 * x[0]
    out[1] = x[0] + mu * x[1] - r2 * x[1]


@njit(RHS_SIG, cache=True)
def _linear(x, p, out):
    out[0] = -x[0] + p[0]
    out[1] = -2.0 * x[1] + p[1]


def _funcs(rhs):
    return ModelFunctions(rhs, missing_jacobian, False)


P3 = 2.0


def ab_fold(u2):
    return 1.0 - 1.0 / u2, (u2 - 1.0) * np.exp(-u2), (1.0 + P3) * u2**2 / (u2 - 1.0)


def ab_hopf(u2):
    E = (1.0 + P3) * (u2 - 1.0) - 1.0
    return E / (1.0 + E), E * np.exp(-u2), (1.0 + P3) * u2 * (1.0 + E) / E, (1.0 + P3) * (P3 * (u2 - 1.0) - 1.0)


AB_BT = np.array([1.0 / 3.0, 1.5, 0.5 * np.exp(-1.5), 13.5])
AB_CP = np.array([0.5, 2.0, np.exp(-2.0), 12.0])


def _kinds(curve, kind):
    return [s for s in curve.special if s.kind == kind]


def _consecutive_ok(curve, ds_max):
    steps = np.linalg.norm(np.diff(curve.points, axis=0), axis=1)
    return steps.max() <= 2.0 * ds_max + 1e-12 and steps.min() > 0.0


# ------------------------------------------------------------------ fold curves


def test_cusp_normal_form_fold_curve_and_cusp():
    st = CurveSettings(ds=0.05, ds_max=0.1, max_points=400, pa_min=-2, pa_max=2, pb_min=-1, pb_max=3)
    # start near the fold x = 0.5 (b2 = 0.75, b1 = -0.25) with a perturbed guess
    c = continue_fold_curve(_funcs(_cusp), [0.52, 0.01], [-0.25, 0.76], 0, 1, st, both_directions=True)
    assert c.status.ok, c.message
    x, b1, b2 = c.x[:, 0], c.pa, c.pb
    assert x.min() < -0.8 and x.max() > 0.8  # both directions, through the cusp
    assert np.max(np.abs(b2 - 3 * x**2)) < TOL
    assert np.max(np.abs(b1 + 2 * x**3)) < TOL
    assert np.max(np.abs(27 * b1**2 - 4 * b2**3)) < TOL
    assert np.max(np.abs(c.x[:, 1])) < TOL
    # one eigenvalue zero at every point, the other -1
    ev = np.sort_complex(c.eigenvalues)
    assert np.max(np.abs(np.abs(ev).min(axis=1))) < TOL
    assert _consecutive_ok(c, st.ds_max)
    cps = _kinds(c, CurveSpecialKind.CP)
    assert len(cps) == 1 and cps[0].located
    assert np.max(np.abs(cps[0].point)) < TOL
    assert not _kinds(c, CurveSpecialKind.BT) and not _kinds(c, CurveSpecialKind.ZH)
    # index points at the curve point just before the cusp
    i = cps[0].index
    assert c.x[i, 0] * c.x[i + 1, 0] <= 0.0


def test_ab_reaction_fold_curve_cusp_and_bt():
    f = get_model("ab_reaction").funcs
    u1, p1, p2 = ab_fold(3.0)
    st = CurveSettings(ds=0.02, ds_max=0.2, max_points=2000, pa_min=0, pa_max=1, pb_min=0, pb_max=40)
    c = continue_fold_curve(f, [u1 + 1e-3, 3.0 - 1e-3], [p1, p2 * 1.001, P3], 0, 1, st, both_directions=True)
    assert c.status == BranchStatus.RANGE, c.message
    u1c, u2c = c.x[:, 0], c.x[:, 1]
    e1, ep1, ep2 = ab_fold(u2c)
    assert np.max(np.abs(u1c - e1)) < TOL
    assert np.max(np.abs(c.pa - ep1)) < TOL
    assert np.max(np.abs(c.pb - ep2) / ep2) < TOL
    assert u2c.min() < 1.2 and u2c.max() > 10.0  # the whole curve inside p2 < 40
    assert _consecutive_ok(c, st.ds_max)
    cps = _kinds(c, CurveSpecialKind.CP)
    bts = _kinds(c, CurveSpecialKind.BT)
    assert len(cps) == 1 and len(bts) == 1
    assert cps[0].located and bts[0].located
    assert np.max(np.abs(cps[0].point - AB_CP)) < TOL
    assert np.max(np.abs(bts[0].point - AB_BT)) < TOL
    # at BT a double zero eigenvalue (size ~ sqrt of the location error)
    assert np.max(np.abs(bts[0].eigenvalues)) < 1e-5


def test_fold_start_failure_is_reported():
    st = CurveSettings(max_points=50)
    c = continue_fold_curve(_funcs(_linear), [0.0, 0.0], [0.0, 0.0], 0, 1, st)
    assert c.status == BranchStatus.START_FAILED
    assert "did not converge" in c.message or "singular" in c.message
    h = continue_hopf_curve(_funcs(_linear), [0.0, 0.0], [0.0, 0.0], 0, 1, 1.0, st)
    assert h.status == BranchStatus.START_FAILED


# ------------------------------------------------------------------ Hopf curves


def _check_hopf_eigenvalues(h, tol=TOL):
    """Every point: a pair +-i sqrt(kappa) (kappa > 0) or +-sqrt(-kappa) (kappa < 0) of eig(A).

    Two eigenvalues with |l^2 + kappa| < tol max(1, 2 sqrt|kappa|) everywhere; away from BT
    (|kappa| > 1e-6, where the pair is not a near-Jordan block) directly |l -+ i sqrt(kappa)| < tol.
    """
    for ev, k in zip(h.eigenvalues, h.kappa):
        r = np.sort(np.abs(ev**2 + k))
        assert r[1] < tol * max(1.0, 2.0 * np.sqrt(abs(k))), (ev, k)
        if abs(k) > 1e-6:
            target = 1j * np.sqrt(k) if k > 0 else np.sqrt(-k) + 0j
            for tgt in (target, -target):
                assert np.min(np.abs(ev - tgt)) < tol, (ev, k)


def test_ab_reaction_hopf_curve_bt_and_neutral_saddle():
    f = get_model("ab_reaction").funcs
    u1, p1, p2, k = ab_hopf(2.5)
    st = CurveSettings(ds=0.02, ds_max=0.2, max_points=3000, pa_min=0, pa_max=1, pb_min=0, pb_max=40)
    h = continue_hopf_curve(f, [u1, 2.5], [p1, p2 * 1.0001, P3], 0, 1, np.sqrt(k) * 1.01, st, both_directions=True)
    assert h.status == BranchStatus.RANGE, h.message
    u1c, u2c = h.x[:, 0], h.x[:, 1]
    e1, ep1, ep2, ek = ab_hopf(u2c)
    assert np.max(np.abs(u1c - e1)) < TOL
    assert np.max(np.abs(h.pa - ep1)) < TOL
    assert np.max(np.abs(h.pb - ep2) / ep2) < TOL
    assert np.max(np.abs(h.kappa - ek)) < TOL
    # beyond BT (u2 < 1.5) the curve is a neutral-saddle curve
    assert u2c.min() < 1.45 and u2c.max() > 10.0
    assert np.all(h.neutral_saddle == (u2c < 1.5))
    assert np.all(np.isnan(h.l1[h.kappa <= 0])) and np.all(np.isfinite(h.l1[h.kappa > 0]))
    _check_hopf_eigenvalues(h)
    assert _consecutive_ok(h, st.ds_max)
    bts = _kinds(h, CurveSpecialKind.BT)
    assert len(bts) == 1 and bts[0].located
    assert np.max(np.abs(bts[0].point[:4] - AB_BT)) < TOL
    assert abs(bts[0].kappa) < TOL
    # the Hopf curve ends on the fold curve at the same BT point
    fu1, fp1, fp2 = ab_fold(bts[0].x[1])
    assert abs(bts[0].pa - fp1) < TOL and abs(bts[0].pb - fp2) < TOL


def _gh_lyapunov_quantity_ab(u2):
    """Guckenheimer-Holmes planar quantity a (eq. 3.4.11) at the ab_reaction Hopf point u2 (sympy)."""
    sp = pytest.importorskip("sympy")
    U1, U2, P1, P2 = sp.symbols("u1 u2 p1 p2")
    F = sp.Matrix([-U1 + P1 * (1 - U1) * sp.exp(U2), -U2 + P1 * P2 * (1 - U1) * sp.exp(U2) - P3 * U2])
    u1, p1, p2, kappa = ab_hopf(u2)
    subs = {U1: u1, U2: u2, P1: p1, P2: p2}
    A = np.array(F.jacobian([U1, U2]).subs(subs).evalf(30), dtype=float)
    om = np.sqrt(kappa)
    w, vecs = np.linalg.eig(A)
    q = vecs[:, np.argmin(np.abs(w - 1j * om))]
    T = np.column_stack([q.real, -q.imag])  # T^-1 A T = [[0, -om], [om, 0]]
    Ti = np.linalg.inv(T)
    X1, X2 = sp.symbols("x1 x2")
    shift = sp.Matrix([u1, u2]) + sp.Matrix(T.tolist()) * sp.Matrix([X1, X2])
    G = sp.Matrix(Ti.tolist()) * F.subs({P1: p1, P2: p2}).subs({U1: shift[0], U2: shift[1]}, simultaneous=True)

    def d(expr, *vs):
        return float(sp.diff(expr, *vs).subs({X1: 0, X2: 0}).evalf(30))

    f, g = G[0], G[1]
    return (d(f, X1, X1, X1) + d(f, X1, X2, X2) + d(g, X1, X1, X2) + d(g, X2, X2, X2)) / 16.0 + (
        d(f, X1, X2) * (d(f, X1, X1) + d(f, X2, X2))
        - d(g, X1, X2) * (d(g, X1, X1) + d(g, X2, X2))
        - d(f, X1, X1) * d(g, X1, X1)
        + d(f, X2, X2) * d(g, X2, X2)
    ) / (16.0 * om)


def test_ab_reaction_bautin_point_against_planar_formula():
    from scipy.optimize import brentq

    f = get_model("ab_reaction").funcs
    u1, p1, p2, k = ab_hopf(2.5)
    st = CurveSettings(ds=0.02, ds_max=0.2, max_points=3000, pa_min=0, pa_max=1, pb_min=0, pb_max=40)
    h = continue_hopf_curve(f, [u1, 2.5], [p1, p2, P3], 0, 1, np.sqrt(k), st, direction=1)
    ghs = _kinds(h, CurveSpecialKind.GH)
    assert len(ghs) == 1 and ghs[0].located, h.special
    u2_gh = brentq(_gh_lyapunov_quantity_ab, 1.6, 2.0, xtol=1e-13)
    assert abs(ghs[0].x[1] - u2_gh) < TOL
    e1, ep1, ep2, ek = ab_hopf(u2_gh)
    assert abs(ghs[0].pa - ep1) < TOL and abs(ghs[0].pb - ep2) < 1e-7
    # sign of l1 agrees with the planar quantity at a few points (kappa > 0)
    for i in range(0, h.n_points, max(1, h.n_points // 8)):
        if h.kappa[i] > 0.05 and abs(h.x[i, 1] - u2_gh) > 0.05:
            assert np.sign(h.l1[i]) == np.sign(_gh_lyapunov_quantity_ab(h.x[i, 1]))


def test_brusselator_hopf_curve_without_jacobian():
    m = get_model("brusselator")
    assert not m.has_jac
    a = 1.0
    st = CurveSettings(ds=0.02, ds_max=0.1, max_points=2000, pa_min=0.2, pa_max=3.0, pb_min=0, pb_max=20)
    h = continue_hopf_curve(m.funcs, [a, 2.0 / a], [a, 2.05], 0, 1, 0.9, st, both_directions=True)
    assert h.status == BranchStatus.RANGE, h.message
    A, B = h.pa, h.pb
    assert A.min() < 0.21 and A.max() > 2.99
    assert np.max(np.abs(B - 1 - A**2)) < TOL
    assert np.max(np.abs(h.x[:, 0] - A)) < TOL
    assert np.max(np.abs(h.x[:, 1] - B / A)) < TOL
    assert np.max(np.abs(h.omega - A)) < TOL
    _check_hopf_eigenvalues(h)
    # l1 of the Brusselator at the Hopf point: negative (supercritical) all along
    assert np.all(h.l1 < 0)


def test_bautin_normal_form_l1_along_curve_and_gh_point():
    p = np.array([0.25, -0.5, 0.3, -1.0])  # mu, c, d, e
    st = CurveSettings(ds=0.02, ds_max=0.05, max_points=2000, pa_min=-1, pa_max=1, pb_min=-0.8, pb_max=0.8)
    h = continue_hopf_curve(_funcs(_bautin), [0.25, 0.0], p, 0, 1, 1.2, st, both_directions=True)
    assert h.status == BranchStatus.RANGE, h.message
    mu, c = h.pa, h.pb
    assert c.min() < -0.79 and c.max() > 0.79
    assert np.max(np.abs(mu - c**2)) < TOL
    assert np.max(np.abs(h.x[:, 0] - mu)) < TOL and np.max(np.abs(h.x[:, 1])) < TOL
    assert np.max(np.abs(h.omega - (1 + c**2))) < TOL
    assert np.max(np.abs(h.l1 - c / (1 + c**2))) < 1e-7
    _check_hopf_eigenvalues(h)
    ghs = _kinds(h, CurveSpecialKind.GH)
    assert len(ghs) == 1 and ghs[0].located
    assert abs(ghs[0].pb) < TOL and abs(ghs[0].pa) < TOL and abs(ghs[0].kappa - 1) < TOL


def test_zero_hopf_on_fold_and_hopf_curves():
    fz = _funcs(_zero_hopf)
    st = CurveSettings(ds=0.02, ds_max=0.05, max_points=1000, pa_min=-1, pa_max=1, pb_min=-0.6, pb_max=0.6)
    c = continue_fold_curve(fz, [0.01, 0.0, 0.0], [0.0, -0.5], 0, 1, st, direction=1)
    assert c.status == BranchStatus.RANGE, c.message
    assert np.max(np.abs(c.pa)) < TOL and np.max(np.abs(c.x)) < TOL
    assert c.pb.min() < -0.49 and c.pb.max() > 0.59
    zh = _kinds(c, CurveSpecialKind.ZH)
    assert len(zh) == 1 and zh[0].located and abs(zh[0].pb) < TOL
    # Hopf curve b1 = x^2, b2 = -x (omega = 1) through the same ZH point (x changes sign there)
    x0 = 0.5
    h = continue_hopf_curve(fz, [x0, 0.0, 0.0], [x0**2, -x0], 0, 1, 1.0, st, both_directions=True)
    assert h.status == BranchStatus.RANGE, h.message
    x = h.x[:, 0]
    assert x.min() < -0.4 and x.max() > 0.55
    assert np.max(np.abs(h.pa - x**2)) < TOL and np.max(np.abs(h.pb + x)) < TOL
    assert np.max(np.abs(h.kappa - 1)) < TOL
    _check_hopf_eigenvalues(h)
    zh = _kinds(h, CurveSpecialKind.ZH)
    assert len(zh) == 1 and zh[0].located
    assert np.max(np.abs(zh[0].point[:5])) < TOL


def test_double_hopf_on_hopf_curve():
    st = CurveSettings(ds=0.02, ds_max=0.05, max_points=1000, pa_min=-1, pa_max=1, pb_min=-0.5, pb_max=0.5)
    h = continue_hopf_curve(_funcs(_double_hopf), np.zeros(4), [0.0, -0.4], 0, 1, 1.0, st)
    assert h.status == BranchStatus.RANGE, h.message
    assert np.max(np.abs(h.pa)) < TOL and np.max(np.abs(h.kappa - 1)) < TOL
    _check_hopf_eigenvalues(h)
    hh = _kinds(h, CurveSpecialKind.HH)
    assert len(hh) == 1 and hh[0].located and abs(hh[0].pb) < TOL
    # the second pair +-2i at the double Hopf point
    assert np.min(np.abs(hh[0].eigenvalues - 2j)) < 1e-7
    assert not _kinds(h, CurveSpecialKind.ZH) and not _kinds(h, CurveSpecialKind.BT)


def test_closed_hopf_curve():
    st = CurveSettings(ds=0.05, ds_max=0.1, max_points=1000)
    h = continue_hopf_curve(_funcs(_hopf_circle), [0.0, 0.0], [0.6, 0.8], 0, 1, 1.0, st)
    assert h.status == BranchStatus.CLOSED, h.message
    r = np.hypot(h.pa, h.pb)
    assert np.max(np.abs(r - 1)) < TOL
    ang = np.unwrap(np.arctan2(h.pb, h.pa))
    assert abs(abs(ang[-1] - ang[0]) - 2 * np.pi) < 0.2
    assert h.pa[1] > h.pa[0]  # direction +1: p_a increases first


def test_direction_and_join():
    f = get_model("ab_reaction").funcs
    u1, p1, p2, k = ab_hopf(2.5)
    st = CurveSettings(ds=0.02, ds_max=0.2, max_points=20)
    up = continue_hopf_curve(f, [u1, 2.5], [p1, p2, P3], 0, 1, np.sqrt(k), st, direction=1)
    dn = continue_hopf_curve(f, [u1, 2.5], [p1, p2, P3], 0, 1, np.sqrt(k), st, direction=-1)
    both = continue_hopf_curve(f, [u1, 2.5], [p1, p2, P3], 0, 1, np.sqrt(k), st, both_directions=True)
    assert up.status == dn.status == BranchStatus.MAX_POINTS
    assert up.pa[1] > up.pa[0] and dn.pa[1] < dn.pa[0]
    assert both.n_points == up.n_points + dn.n_points - 1
    assert both.start_index == dn.n_points - 1
    np.testing.assert_array_equal(both.points[both.start_index :], up.points)
    np.testing.assert_array_equal(both.points[: both.start_index + 1], dn.points[::-1])
    du2 = np.diff(both.x[:, 1])  # u2 is monotone along the Hopf curve (closed-form parameter)
    assert np.all(du2 > 0) or np.all(du2 < 0)


def test_second_process_hits_the_cache():
    code = textwrap.dedent(
        """
        import json, numpy as np
        from krit_cli.models import get_model
        from krit_cli.numerics.curves import kernel as curves_core
        from krit_cli.numerics.curves.continuation import continue_fold_curve, CurveSettings
        f = get_model("ab_reaction").funcs
        c = continue_fold_curve(f, [2/3, 3.0], [2*np.exp(-3), 13.5, 2.0], 0, 1, CurveSettings(max_points=5))
        s = curves_core.curve_entry.stats
        print(json.dumps([sum(s.cache_hits.values()), sum(s.cache_misses.values()), int(c.n_points)]))
        """
    )
    out = None
    for _ in range(2):  # the first run may compile and write the cache
        res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        out = json.loads(res.stdout.strip().splitlines()[-1])
    hits, misses, npts = out
    assert hits >= 1 and misses == 0 and npts == 5


def test_ab_reaction_fold_curve_in_p1_p3():
    """Fold curve in (p1, p3) at p2 = 14 (non-adjacent parameter indices):
    p3 = p2 (u2 - 1) / u2^2 - 1, p1 = (u2 - 1) e^{-u2}, u1 = 1 - 1/u2."""
    f = get_model("ab_reaction").funcs
    P2 = 14.0
    u2 = 3.0
    p3 = P2 * (u2 - 1) / u2**2 - 1
    st = CurveSettings(ds=0.02, ds_max=0.2, max_points=2000, pa_min=0, pa_max=1, pb_min=0.0, pb_max=5)
    c = continue_fold_curve(f, [1 - 1 / u2, u2], [(u2 - 1) * np.exp(-u2), P2, p3 * 1.001], 0, 2, st,
                            both_directions=True)
    assert c.status == BranchStatus.RANGE, c.message
    U2 = c.x[:, 1]
    assert np.max(np.abs(c.x[:, 0] - (1 - 1 / U2))) < TOL
    assert np.max(np.abs(c.pa - (U2 - 1) * np.exp(-U2))) < TOL
    assert np.max(np.abs(c.pb - (P2 * (U2 - 1) / U2**2 - 1))) < TOL
    assert U2.min() < 1.2 and U2.max() > 5.0
    # p3(u2) has its maximum at u2 = 2 where p1'(u2) = 0 too: the cusp, at p3 = p2/4 - 1 = 2.5
    cps = _kinds(c, CurveSpecialKind.CP)
    assert len(cps) == 1 and cps[0].located
    assert abs(cps[0].x[1] - 2.0) < TOL and abs(cps[0].pb - 2.5) < TOL
    np.testing.assert_allclose(cps[0].p, [np.exp(-2.0), P2, 2.5], atol=TOL)


@pytest.mark.parametrize("direction", [1, -1])
def test_hopf_curve_from_bogdanov_takens_point(direction):
    """Switching: the Hopf curve started (omega0 = 0) at the BT point found on the fold curve follows the
    closed form on the Hopf side (kappa > 0) or the neutral-saddle side (kappa < 0)."""
    f = get_model("ab_reaction").funcs
    u1, p1, p2 = ab_fold(3.0)
    st = CurveSettings(ds=0.02, ds_max=0.2, max_points=2000, pa_min=0, pa_max=1, pb_min=0, pb_max=40)
    c = continue_fold_curve(f, [u1, 3.0], [p1, p2, P3], 0, 1, st)
    bt = _kinds(c, CurveSpecialKind.BT)
    assert len(bt) == 1
    h = continue_hopf_curve(f, bt[0].x, bt[0].p, 0, 1, 0.0, st, direction=direction)
    assert h.status == BranchStatus.RANGE, h.message
    assert abs(h.kappa[0]) < TOL
    side = np.sign(h.kappa[1:])
    assert np.all(side == side[0])
    e1, ep1, ep2, ek = ab_hopf(h.x[:, 1])
    assert np.max(np.abs(h.pa - ep1)) < TOL and np.max(np.abs(h.kappa - ek)) < TOL
    assert np.max(np.abs(h.pb - ep2) / ep2) < TOL
    _check_hopf_eigenvalues(h)


def test_hopf_curve_from_zero_hopf_point():
    fz = _funcs(_zero_hopf)
    st = CurveSettings(ds=0.02, ds_max=0.05, max_points=1000, pa_min=-1, pa_max=1, pb_min=-0.6, pb_max=0.6)
    c = continue_fold_curve(fz, [0.01, 0.0, 0.0], [0.0, -0.5], 0, 1, st)
    zh = _kinds(c, CurveSpecialKind.ZH)
    assert len(zh) == 1
    omega0 = np.max(np.abs(zh[0].eigenvalues.imag))
    assert abs(omega0 - 1) < TOL
    h = continue_hopf_curve(fz, zh[0].x, zh[0].p, 0, 1, omega0, st, both_directions=True)
    assert h.status == BranchStatus.RANGE, h.message
    x = h.x[:, 0]
    assert x.min() < -0.4 and x.max() > 0.4
    assert np.max(np.abs(h.pa - x**2)) < TOL and np.max(np.abs(h.pb + x)) < TOL


def test_bad_indices_raise_instead_of_corrupting_memory():
    f = get_model("ab_reaction").funcs
    with pytest.raises(ValueError):
        continue_fold_curve(f, [0.5, 2.0], [0.1, 12.0, 2.0], 0, 3)
    with pytest.raises(ValueError):
        continue_hopf_curve(f, [0.5, 2.0], [0.1, 12.0, 2.0], 1, 1, 1.0)


def test_param_vector_of_curve_points():
    f = get_model("ab_reaction").funcs
    u1, p1, p2 = ab_fold(3.0)
    c = continue_fold_curve(f, [u1, 3.0], [p1, p2, P3], 0, 2, CurveSettings(max_points=5))
    for i in range(c.n_points):
        q = c.param_vector(i)
        assert q[1] == p2 and q[0] == c.pa[i] and q[2] == c.pb[i]
        # F = 0 and det A = 0 at the point (independent evaluation through the model)
        m = get_model("ab_reaction")
        assert np.max(np.abs(m.evaluate(c.x[i], q))) < 1e-12
        assert abs(np.linalg.det(m.jacobian(c.x[i], q))) < 1e-10


@njit(RHS_SIG, cache=True)
def _hopf_badly_scaled(x, p, out):
    # z' = (mu + i) z + 2 c (1 - cos|z|) z  (3-jet of the normal form: l1 = c), plus a decoupled
    # state of size 4e4 (like a thrust in newtons): w' = -(w - 4e4) / 2
    mu, c = p[0], p[1]
    r = np.sqrt(x[0] * x[0] + x[1] * x[1])
    g = 2.0 * c * (1.0 - np.cos(r))
    out[0] = mu * x[0] - x[1] + g * x[0]
    out[1] = x[0] + mu * x[1] + g * x[1]
    out[2] = -0.5 * (x[2] - 4.0e4)


def test_l1_with_badly_scaled_states():
    """l1 = c / omega (omega = 1) along the Hopf curve mu = 0 although one state is 4e4 and the
    nonlinearity is not polynomial (finite-difference steps must follow each component's scale)."""
    st = CurveSettings(ds=0.05, ds_max=0.1, max_points=200, pa_min=-1, pa_max=1, pb_min=-1, pb_max=1)
    h = continue_hopf_curve(_funcs(_hopf_badly_scaled), [0.0, 0.0, 4.0e4], [0.0, -0.5], 0, 1, 1.0, st,
                            both_directions=True)
    assert h.status == BranchStatus.RANGE, h.message
    assert h.pb.min() < -0.99 and h.pb.max() > 0.99
    assert np.max(np.abs(h.pa)) < TOL and np.max(np.abs(h.kappa - 1)) < TOL
    assert np.max(np.abs(h.l1 - h.pb)) < 1e-7
    gh = _kinds(h, CurveSpecialKind.GH)
    assert len(gh) == 1 and abs(gh[0].pb) < TOL


def _brusselator_l1_exact(x, a, b, omega, A):
    """Kuznetsov's l1 (<q, q> = 1/2, <p, q> = 1) with the Brusselator's exact multilinear forms:
    f = (a - (b+1) x + x^2 y, b x - x^2 y): B(u, v) = (2 y u1 v1 + 2 x (u1 v2 + u2 v1)) (1, -1),
    C(u, v, w) = 2 (u1 v1 w2 + u1 v2 w1 + u2 v1 w1) (1, -1)."""
    X, Y = x
    e = np.array([1.0, -1.0])

    def B(u, v):
        return (2 * Y * u[0] * v[0] + 2 * X * (u[0] * v[1] + u[1] * v[0])) * e

    def C(u, v, w):
        return 2 * (u[0] * v[0] * w[1] + u[0] * v[1] * w[0] + u[1] * v[0] * w[0]) * e

    w, V = np.linalg.eig(A)
    q = V[:, np.argmin(np.abs(w - 1j * omega))]
    wl, Vl = np.linalg.eig(A.T)
    padj = Vl[:, np.argmin(np.abs(wl + 1j * omega))]
    q = q / np.sqrt(2 * np.vdot(q, q).real)
    padj = padj / np.conj(np.vdot(padj, q))
    qc = np.conj(q)
    r = np.linalg.solve(A, B(q, qc))
    s2 = np.linalg.solve(2j * omega * np.eye(2) - A, B(q, q))
    t = np.vdot(padj, C(q, q, qc)) - 2 * np.vdot(padj, B(q, r)) + np.vdot(padj, B(qc, s2))
    return t.real / (2 * omega)


def test_l1_along_the_hopf_curve_against_exact_multilinear_forms():
    """Brusselator Hopf curve: the finite-difference l1 equals l1 from the exact B and C."""
    m = get_model("brusselator")
    st = CurveSettings(ds=0.05, ds_max=0.1, max_points=60, pa_min=0.3, pa_max=3.0)
    h = continue_hopf_curve(m.funcs, [1.0, 2.0], [1.0, 2.0], 0, 1, 1.0, st, both_directions=True)
    assert h.n_points > 20
    for i in range(0, h.n_points, 5):
        q = h.param_vector(i)
        A = m.jacobian(h.x[i], q)
        l1 = _brusselator_l1_exact(h.x[i], q[0], q[1], h.omega[i], A)
        assert l1 < 0
        assert abs(h.l1[i] - l1) < 1e-7 * max(1.0, abs(l1))

