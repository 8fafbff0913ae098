"""Test functions, multilinear forms and the first Lyapunov coefficient (numerics.bifurcation)."""

import numpy as np
import pytest
from numba import njit

from krit_cli.numerics.equilibria.detect import bilinear, first_lyapunov, hopf_test
from krit_cli.numerics.core.stability import classify as stability_class
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.equilibria import continue_equilibrium
from krit_cli.numerics.core.results import BranchStatus, ContinuationSettings, SpecialKind, Stability
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions


def test_stability_classes():
    c = np.complex128
    assert stability_class(np.array([-1, -2 + 1j, -2 - 1j], dtype=c)) == Stability.STABLE
    assert stability_class(np.array([0.5, -2 + 1j, -2 - 1j], dtype=c)) == Stability.APERIODIC
    assert stability_class(np.array([-0.5, 0.1 + 1j, 0.1 - 1j], dtype=c)) == Stability.OSCILLATORY
    assert stability_class(np.array([0.5, 0.1 + 1j, 0.1 - 1j], dtype=c)) == Stability.MIXED


def test_hopf_test_sign_and_kappa():
    c = np.complex128
    # complex pair Re = -0.1 / +0.1: g = sign * 0.2 (the pair sum), kappa = omega^2 + Re^2
    g1, k1 = hopf_test(np.array([-3.0, -0.1 + 2j, -0.1 - 2j], dtype=c))
    g2, k2 = hopf_test(np.array([-3.0, 0.1 + 2j, 0.1 - 2j], dtype=c))
    assert g1 * g2 < 0 and abs(abs(g1) - 0.2) < 1e-14 and k1 == pytest.approx(4.01)
    # neutral saddle: real pair 1, -1.1 -> kappa < 0
    g3, k3 = hopf_test(np.array([1.0, -1.1, -5.0], dtype=c))
    assert abs(g3) == pytest.approx(0.1) and k3 < 0


@njit(RHS_SIG, cache=True)
def _poly(x, p, out):
    # quadratic + cubic terms: B(u, v) and C known exactly
    out[0] = 2.0 * x[0] * x[1] - x[1] * x[1] + 0.5 * x[0] ** 3
    out[1] = x[0] * x[0] + 3.0 * x[0] * x[1] * x[1]


def test_bilinear_form_fd_accuracy():
    x = np.array([0.3, -0.7])
    p = np.zeros(1)
    u = np.array([0.6, 0.8])
    v = np.array([-0.3, 1.1])
    out = np.empty(2)
    bilinear(_poly, x, p, u, v, out)
    # exact: B(u, v) = sum_jk d2F/dxj dxk u_j v_k at x
    H0 = np.array([[3.0 * x[0], 2.0], [2.0, -2.0]])
    H1 = np.array([[2.0, 6.0 * x[1]], [6.0 * x[1], 6.0 * x[0]]])
    exact = np.array([u @ H0 @ v, u @ H1 @ v])
    np.testing.assert_allclose(out, exact, rtol=1e-9, atol=1e-10)


@njit(RHS_SIG, cache=True)
def _planar_hopf(x, p, out):
    # x' = mu x - w y + f(x, y), y' = w x + mu y + g(x, y)
    mu, w = p[0], p[1]
    X, Y = x[0], x[1]
    f = 0.7 * X * X - 1.3 * X * Y + 0.4 * Y * Y - 0.9 * X ** 3 + 0.5 * X * Y * Y + 0.2 * X * X * Y
    g = -0.6 * X * X + 0.8 * X * Y + 1.1 * Y * Y + 0.3 * X * X * Y - 0.7 * Y ** 3 + 0.25 * X ** 3
    out[0] = mu * X - w * Y + f
    out[1] = w * X + mu * Y + g


def _gh_coefficient(w):
    """Guckenheimer & Holmes (1983) eq. (3.4.11): r' = a r^3 for x' = -w y + f, y' = w x + g."""
    fxx, fxy, fyy = 1.4, -1.3, 0.8
    gxx, gxy, gyy = -1.2, 0.8, 2.2
    fxxx, fxyy = -5.4, 1.0
    gxxy, gyyy = 0.6, -4.2
    return (fxxx + fxyy + gxxy + gyyy) / 16.0 + (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / (16.0 * w)


@pytest.mark.parametrize("w", [1.0, 2.5])
def test_l1_planar_against_guckenheimer_holmes(w):
    """l1 (normalised <q, q> = 1/2) equals a / w with a of Guckenheimer & Holmes' formula."""
    funcs = ModelFunctions(_planar_hopf, missing_jacobian, False)
    br = continue_equilibrium(funcs, np.zeros(2), np.array([-0.5, w]), 0, ContinuationSettings(param_min=-0.5, param_max=0.5))
    hbs = [s for s in br.special if s.kind == SpecialKind.HB]
    assert len(hbs) == 1 and abs(hbs[0].param) <= 1e-9
    a = _gh_coefficient(w)
    assert hbs[0].l1 == pytest.approx(a / w, rel=1e-6)


def test_first_lyapunov_direct_call_normalisation_invariant():
    """first_lyapunov does its own normalisation: scaling q and p changes nothing."""
    funcs = ModelFunctions(_planar_hopf, missing_jacobian, False)
    w = 1.7
    q = np.array([1.0, -1.0j])
    l_a = first_lyapunov(funcs, np.zeros(2), np.array([0.0, w]), w, q, q)
    l_b = first_lyapunov(funcs, np.zeros(2), np.array([0.0, w]), w, (3 - 2j) * q, 0.1j * q)
    assert l_a == pytest.approx(_gh_coefficient(w) / w, rel=1e-6)
    assert l_b == pytest.approx(l_a, rel=1e-12)


@njit(RHS_SIG, cache=True)
def _sqrt_end(x, p, out):
    # x = sqrt(1 - mu): the branch ends at mu = 1 where F becomes NaN for mu > 1
    out[0] = x[0] - np.sqrt(1.0 - p[0])


@njit(RHS_SIG, cache=True)
def _kink(x, p, out):
    # x = sqrt(max(1 - mu, 0)): a 90 degree corner at (0, 1), then x = 0
    out[0] = x[0] - np.sqrt(max(1.0 - p[0], 0.0))


def test_nonfinite_and_step_too_small_keep_points():
    s = ContinuationSettings(param_min=-1.0, param_max=3.0, ds=0.05, ds_max=0.05, ds_min=1e-6)
    br = continue_equilibrium(ModelFunctions(_sqrt_end, missing_jacobian, False), [1.0], np.zeros(1), 0, s)
    assert br.status in (BranchStatus.NONFINITE, BranchStatus.STEP_TOO_SMALL) and not br.status.ok
    assert br.n_points > 10 and br.newton_failures > 0
    np.testing.assert_allclose(br.points[:, 0], np.sqrt(1.0 - br.points[:, 1]), atol=1e-9)
    assert br.points[-1, 1] > 0.9
    br = continue_equilibrium(ModelFunctions(_kink, missing_jacobian, False), [1.0], np.zeros(1), 0, s)
    assert br.status == BranchStatus.STEP_TOO_SMALL
    assert "ds_min" in br.message and br.n_points > 10 and br.points[-1, 1] > 0.9


@njit(RHS_SIG, cache=True)
def _planar_hopf_with_large_state(x, p, out):
    # the planar system above plus a decoupled, stable state sitting at 4e4 (a thrust in N)
    _planar_hopf(x[:2].copy(), p, out[:2])
    out[2] = -(x[2] - 4.0e4) / 50.0


def test_l1_on_badly_scaled_state():
    """A large decoupled state must not spoil the finite-difference multilinear forms.

    Regression: steps taken relative to max|x_i| moved the O(1) components by O(100)
    and returned l1 ~ 1e-7 instead of the Guckenheimer-Holmes value.
    """
    w = 1.3
    funcs = ModelFunctions(_planar_hopf_with_large_state, missing_jacobian, False)
    x = np.array([0.0, 0.0, 4.0e4])
    q = np.array([1.0, -1.0j, 0.0])
    l1 = first_lyapunov(funcs, x, np.array([0.0, w]), w, q, q)
    assert l1 == pytest.approx(_gh_coefficient(w) / w, rel=1e-6)
